//! The `auto` estimator's measure of the planet's shadow.

use super::*;

/// `auto`'s measure of the planet's shadow, the lit share of the zenith column's scattering,
/// against its closed form for one exponential constituent (scale height `H`, top `T`): the
/// zenith line from the ground leaves the shadow cylinder of radius `R` (the planet's radius)
/// at `h_s = R / cos δ − R` for a star `δ` below the horizon, so from a camera 1 m up the share
/// is `(e^{−h_s/H} − e^{−T/H}) / (e^{−1 m/H} − e^{−T/H})` (to 1e-6), 1 for a star above the
/// horizon — also under a declared lowest terrain of −8848 m (the Everest cylinder, which bounds
/// the samplers' shadow and casts none: taking it for the shadow gives 1 for 0.886 at 1° down); a wrong
/// cylinder, column or constituent weighting misses by far more.
#[test]
fn lit_share_of_the_zenith_matches_its_closed_form() {
    let (h, top) = (8000.0, 100_000.0);
    for (depression, lowest) in [-10.0, 1.0, 2.0, 3.5, 5.711]
        .into_iter()
        .flat_map(|d| [(d, 0.0), (d, -8848.0)])
    {
        let s = Scene::from_str(
            "one.toml",
            &format!(
                "[planet]\nlowest_elevation_m = {lowest}\n\
                 [star]\nelevation_deg = {}\n[atmosphere]\ntop_altitude_m = {top}\n\
                 [[atmosphere.constituent]]\nname = \"air\"\n\
                 density = {{ type = \"exponential\", scale_height_m = {h} }}\n\
                 scattering = {{ type = \"rayleigh\" }}\nphase = {{ type = \"rayleigh\" }}\n\
                 [camera]\naltitude_m = 1.0\n",
                -depression
            ),
            &[],
        )
        .unwrap();
        let world = &s.world;
        let got = lit_share_of_zenith(world, s.camera.position, world.lights()[0].direction());
        let r = world.atmosphere.planet_radius;
        let want = if depression <= 0.0 {
            1.0
        } else {
            // The shadow's edge and the camera as altitudes above the ground (radius `R`).
            let hs = r / f64::to_radians(depression).cos() - r;
            ((-hs / h).exp() - (-top / h).exp()) / ((-1.0 / h).exp() - (-top / h).exp())
        };
        assert!(
            (got - want).abs() <= 1e-6 * want,
            "{depression}°, lowest terrain {lowest} m: {got} against {want}"
        );
    }
}
