//! Estimators, renders and ephemerides against published values, closed forms and references.

mod belt_of_venus;
mod disort;
mod moon;
mod multiple;
mod night;
mod render;
mod solar_position;
mod twilight;
