//! The chain in output: the unit, wheel and joint keys every command shares are
//! `atv-records`' ([`atv_records::chain`]); tables name units the same way.

pub use atv_records::chain::display_name;
