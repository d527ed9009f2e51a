//! Editing a scene as data: `scene.edit(|d| d.star.elevation_deg = Some(-12.0))` changes the
//! typed description, validates it again and rebuilds the runtime objects, keeping the
//! radiance guide when its key matches. `with_changes` applies text overrides, for the two
//! places a user types them: `--set` and `compare --variant`.

use super::load::file_with_overrides;
use super::schema::SceneFile;
use super::{Scene, SceneError};
use crate::distance::DistanceSamplerKind;
use crate::guide::LazyGuide;
use crate::integrator::Integrator;
use std::sync::Arc;

impl Scene {
    /// This scene with its description changed by `edit` (typed: `scene.edit(|d|
    /// d.star.elevation_deg = Some(-12.0))`), validated again and rebuilt; the radiance guide is
    /// reused when it was built alike.
    pub fn edit(&self, edit: impl FnOnce(&mut SceneFile)) -> Result<Scene, SceneError> {
        let mut file = self.file.clone();
        edit(&mut file);
        let mut scene = Scene::build_reusing(&self.source, file, self.guide_table())?;
        scene.deprecated = self.deprecated.clone();
        Ok(scene)
    }

    /// The radiance guide's table, for rebuilds that may reuse it.
    fn guide_table(&self) -> Option<&Arc<LazyGuide>> {
        match &self.integrator {
            Integrator::Multiple(m) => m.guide.as_ref().map(|g| &g.table),
            Integrator::Single(_) => None,
        }
    }

    /// The same scene with another distance sampler.
    pub fn with_sampler(&self, sampler: DistanceSamplerKind) -> Scene {
        self.edit(|f| f.render.distance = sampler)
            .expect("a valid scene stays valid with another sampler")
    }

    /// The same scene with another seed and sample count (`spp` ≥ 1).
    pub fn with_seed_and_spp(&self, seed: u64, spp: u32) -> Scene {
        self.edit(|f| {
            f.render.seed = seed;
            f.render.spp = spp.max(1);
        })
        .expect("a valid scene stays valid with another seed")
    }

    /// The same scene with the top-level tables `remove` dropped and `key=value` overrides
    /// applied (as `--set` does), validated again; the radiance guide is kept when it was built
    /// alike (it does not depend on the star's direction). For sweeps: `dusk twilight` moves the
    /// star and swaps the camera this way.
    /// The same scene with the top-level tables `remove` dropped and `key=value` overrides
    /// applied (as `--set` does; old key names with a deprecation warning), validated again;
    /// the radiance guide is kept when it was built alike.
    pub fn with_changes(&self, remove: &[&str], overrides: &[String]) -> Result<Scene, SceneError> {
        let mut value = toml::Table::try_from(&self.file).map_err(|e| SceneError(format!("{}: {e}", self.source)))?;
        for key in remove {
            value.remove(*key);
        }
        let (file, deprecated) = file_with_overrides(&self.source, value, overrides)?;
        let mut scene = Scene::build_reusing(&self.source, file, self.guide_table())?;
        scene.deprecated = self.deprecated.iter().cloned().chain(deprecated).collect();
        Ok(scene)
    }

    /// Builds what the integrator precomputes (the radiance guide, otherwise built when the
    /// first path needs it), so that the timings that follow count the rendering alone.
    pub fn prepare(&self) {
        if let Some(g) = self.guide_table() {
            g.get(&self.world);
        }
    }
}
