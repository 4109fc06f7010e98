//! Obstacle-crossing plans: how to drive the cylinders and sprockets over a vertical wall.
//!
//! This crate will own the five-phase vertical-wall crossing of the paper's Section 5.3:
//! the key attitude of each phase and the smallest stroke change that clears the wall, the
//! phase timing from the geometry of sprocket and idler envelopes, the sprocket speeds at
//! the key moments, monotone PCHIP trajectories through them, and the feasibility checks
//! (stroke range, stroke rate, pitch moment against mechanism capacity, sprocket
//! acceleration) along the sampled plan.
//!
//! It builds on `atv-dynamics` for every attitude and traction balance it needs and does no
//! file or terminal I/O.
//!
//! Nothing is implemented yet; see the project's issue on the wall-crossing planner.
