//! Track–ground contact of one unit side: what the ground does to the track.
//!
//! This crate will own, for one track side with its grounded road wheels:
//!
//! - the linear and quadratic pressure distributions of the paper's eq 38–41, built from
//!   the wheel loads and positions so that they reproduce the side's vertical force and
//!   pitch moment exactly, with their minimum reported (the quadratic one can go negative);
//! - the Janosi–Wong shear stress and the traction it integrates to over the contact
//!   length (eq 42–45), for either slip sign;
//! - the internal and external rolling resistance and the sprocket torque (eq 46–47).
//!
//! It knows the vehicle's track and ground parameters (`atv-vehicle`) and the unit
//! geometry (`atv-kinematics`), and nothing of how a whole vehicle is balanced: wheel loads
//! come in as values from `atv-dynamics`' callers. No file or terminal I/O.
//!
//! Nothing is implemented yet; see the project's issue on pressure and traction.
