//! Whole-vehicle equilibrium: where the articulated vehicle comes to rest, and how it
//! drives.
//!
//! This crate will own:
//!
//! - the static pitch attitude for given cylinder strokes (the paper's Section 4.3): the
//!   rigid two-unit body on twelve torsion-bar wheels per side, with the active-set search
//!   for wheels on their bump stops and the free-wheel rule, Newton steps solved with faer;
//! - the inter-unit coupling force and pitch moments that the pitch mechanism must hold;
//! - the driving equilibrium of eq 50–51 at a steady speed and acceleration, in the
//!   locked, compliant and active modes.
//!
//! It is the only layer below the planner that solves systems, so it is the only one that
//! depends on faer, and faer types never appear in its public API. No file or terminal I/O.
//!
//! Nothing is implemented yet; see the project's issue on the static attitude solver.
