//! The flight environment: the US Standard Atmosphere 1976
//! ([`atmosphere`]), WGS-84 gravity with J2 and the Earth's rotation
//! ([`earth`]), and the wind ([`wind`]).

pub mod atmosphere;
pub mod earth;
pub mod wind;
