//! Atmosphere models from typed parameters: the paper's full model of the Earth's air
//! ([`full_constituents`]) and the night sky's airglow layers ([`airglow_constituents`]).

mod full;
mod night;

pub use full::{DOBSON_UNIT_M2, FullModel, full_constituents};
pub use night::{AIRGLOW_TOP_M, BACKGROUND_V_MAG_ARCSEC2, airglow_constituents};
