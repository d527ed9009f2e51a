//! A guide built on first use and shared between scenes that would build it alike.

use super::RadianceGuide;
use super::grid::GuideResolution;
use crate::world::World;

/// A guide built when a path first needs it (so that loading, validating and re-serialising a
/// scene costs no build): what to build, and the table once built. Threads that ask while it is
/// being built wait for it.
#[derive(Debug)]
pub struct LazyGuide {
    pub resolution: GuideResolution,
    pub wavelengths_nm: [f64; 4],
    pub orders: usize,
    /// What the table depends on in the world it will be built for (the planet, the
    /// atmosphere, the lights but for the star's direction, the night sky): a guide is shared
    /// only between scenes with the same key (empty for a substituted table).
    pub world_key: String,
    cell: std::sync::OnceLock<RadianceGuide>,
}

impl LazyGuide {
    /// A guide to build on first use.
    pub fn new(resolution: GuideResolution, wavelengths_nm: [f64; 4], orders: usize, world_key: String) -> Self {
        LazyGuide {
            resolution,
            wavelengths_nm,
            orders,
            world_key,
            cell: std::sync::OnceLock::new(),
        }
    }

    /// An already built table (for tests that substitute one).
    pub fn built(table: RadianceGuide) -> Self {
        let g = LazyGuide::new(table.resolution(), table.wavelengths_nm, table.orders, String::new());
        g.cell.set(table).expect("a fresh cell");
        g
    }

    /// The table, built for `world` on the first call.
    #[inline]
    pub fn get(&self, world: &World) -> &RadianceGuide {
        self.cell
            .get_or_init(|| RadianceGuide::build_orders(world, self.wavelengths_nm, self.resolution, self.orders))
    }
}

impl PartialEq for LazyGuide {
    /// Equal when they would be built alike (for the same world).
    fn eq(&self, other: &Self) -> bool {
        fn key(g: &LazyGuide) -> (GuideResolution, [f64; 4], usize, &str) {
            (g.resolution, g.wavelengths_nm, g.orders, &g.world_key)
        }
        key(self) == key(other)
    }
}
