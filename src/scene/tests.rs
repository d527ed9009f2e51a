use super::*;
use crate::distance::DistanceSamplerKind;
use crate::integrator::StarLobe;

#[test]
fn default_scene_loads() {
    let s = Scene::load(None, &[]).unwrap();
    assert_eq!(s.world.atmosphere.constituents.len(), 2);
    assert_eq!(s.integrator.sampler(), DistanceSamplerKind::ShadowAware);
    assert!((s.star().direction().z - (-5.711f64).to_radians().sin()).abs() < 1e-12);
    assert!((s.star().angular_radius() - 4.65e-3).abs() < 1e-7);
}

#[test]
fn overrides_change_values_and_are_validated() {
    let s = Scene::load(None, &["star.elevation_deg=-12".into(), "render.distance=nds".into()]).unwrap();
    assert_eq!(s.integrator.sampler(), DistanceSamplerKind::Nds);
    assert!((s.file.star.elevation_deg.unwrap() + 12.0).abs() < 1e-12);
    let e = Scene::load(None, &["star.elevation_deg=120".into()]).unwrap_err().0;
    assert!(
        e.contains("star.elevation_deg") && e.contains("120") && e.contains("-90 and 90"),
        "{e}"
    );
    let e = Scene::load(None, &["render.distance=magic".into()]).unwrap_err().0;
    assert!(e.contains("magic") && e.contains("shadow-aware"), "{e}");
}

#[test]
fn bad_input_names_file_key_value_and_range() {
    let cases: [(&str, &[&str]); 7] = [
        (
            "planet.radius_m=-5.0",
            &["planet.radius_m", "-5", "between 1000 m and 1e10 m"],
        ),
        (
            "camera.altitude_m=-10.0",
            &["camera.altitude_m", "-10", "above the ground"],
        ),
        ("render.spp=0", &["render.spp", "0", "1 to 2^24"]),
        ("camera.width=0", &["camera.width", "1 to 65536"]),
        ("planet.colour=3", &["unknown field", "colour"]),
        ("star.elevation_deg=\"low\"", &["elevation_deg", "invalid type"]),
        (
            "atmosphere.constituent.0.density.scale_height_m=-1",
            &["scale_height_m", "-1", "positive"],
        ),
    ];
    for (set, wants) in cases {
        let e = Scene::from_str("scene.toml", DEFAULT_SCENE, &[set.to_string()])
            .unwrap_err()
            .0;
        assert!(e.starts_with("scene.toml:"), "{e}");
        for w in wants {
            assert!(e.contains(w), "{set}: message {e:?} lacks {w:?}");
        }
    }
    // The same checks apply to the file's own text.
    let text = DEFAULT_SCENE.replace("[planet]\n", "[planet]\nmoons = 1\n");
    let e = Scene::from_str("bad.toml", &text, &[]).unwrap_err().0;
    assert!(e.starts_with("bad.toml:") && e.contains("moons"), "{e}");
}

/// `render.experimental.random_numbers` reaches the render settings (Sobol by default), does
/// not change the reference's cache key, and a bad value names the key and the allowed values.
#[test]
fn pixel_sampler_reaches_the_render_and_is_validated() {
    use crate::sampling::PixelSampler;
    let sobol = Scene::load(None, &[]).unwrap();
    let independent = Scene::load(None, &["render.experimental.random_numbers=independent".into()]).unwrap();
    assert_eq!(sobol.render.pixel_sampler, PixelSampler::Sobol);
    assert_eq!(independent.render.pixel_sampler, PixelSampler::Independent);
    assert_eq!(sobol.reference_key(), independent.reference_key());
    assert!(independent.to_toml().contains("random_numbers = \"independent\""));
    let e = Scene::load(None, &["render.experimental.random_numbers=halton".into()])
        .unwrap_err()
        .0;
    let wanted = ["render.experimental.random_numbers", "halton", "sobol", "independent"];
    assert!(wanted.iter().all(|w| e.contains(w)), "{e}");
}

/// The built-in scene with multiple scattering and the overrides `extra`.
fn multiple(extra: &[&str]) -> Result<Scene, SceneError> {
    let mut o = vec!["render.integrator=multiple".to_string()];
    o.extend(extra.iter().map(|s| s.to_string()));
    Scene::load(None, &o)
}

#[test]
fn ms_estimator_reaches_the_integrator_and_is_validated() {
    let star = |s: &Scene| match &s.integrator {
        Integrator::Multiple(m) => m.star_directed,
        Integrator::Single(_) => panic!("single"),
    };
    assert_eq!(star(&multiple(&[]).unwrap()), None);
    assert_eq!(star(&multiple(&["render.estimator=baseline"]).unwrap()), None);
    let s = multiple(&[
        "render.experimental.estimator=star-directed",
        "render.experimental.star_directed_fraction=0.4",
        "render.experimental.star_directed_g=0.8",
    ])
    .unwrap();
    assert_eq!(star(&s), Some(StarLobe { fraction: 0.4, g: 0.8 }));
    assert_eq!(
        star(&multiple(&["render.experimental.estimator=star-directed"]).unwrap()),
        Some(StarLobe { fraction: 0.3, g: 0.9 })
    );
    // Not physical content: references are shared with the baseline.
    assert_eq!(s.reference_key(), multiple(&[]).unwrap().reference_key());
    let e = multiple(&["render.estimator=guide"]).unwrap_err().0;
    assert!(
        e.contains("guide") && e.contains("star-directed") && e.contains("twilight"),
        "{e}"
    );
    // The guide: its share and grid reach the integrator; the twilight mixture has both.
    let guide = |s: &Scene| match &s.integrator {
        Integrator::Multiple(m) => m.guide.as_ref().map(|g| {
            (
                g.fraction,
                g.max_depth,
                g.table.resolution,
                g.table.orders,
                g.distance_fraction,
                g.product_nee,
                g.roulette,
                g.fraction_broad,
            )
        }),
        Integrator::Single(_) => panic!("single"),
    };
    let small = "render.guide.resolution=[4, 6, 8, 3]";
    let g = multiple(&[
        "render.estimator=guided",
        "render.guide.fraction=0.6",
        "render.guide.max_depth=5",
        "render.guide.orders=2",
        "render.guide.distance_fraction=0.25",
        "render.guide.product_nee=false",
        "render.guide.roulette=false",
        "render.guide.fraction_broad=0.75",
        small,
    ])
    .unwrap();
    let res = crate::guide::GuideResolution {
        altitudes: 4,
        star_angles: 6,
        cosines: 8,
        azimuths: 3,
    };
    assert_eq!(
        (guide(&g), star(&g)),
        (Some((0.6, 5, res, 2, 0.25, false, false, 0.75)), None)
    );
    let t = multiple(&["render.experimental.estimator=twilight", small]).unwrap();
    assert_eq!(
        (guide(&t), star(&t)),
        (
            // The twilight mixture keeps the guide's share everywhere (its lobe takes one too).
            Some((0.6, 32, res, 3, 0.7, true, true, 0.6)),
            Some(StarLobe { fraction: 0.3, g: 0.9 })
        )
    );
    assert_eq!(
        guide(&multiple(&["render.experimental.estimator=star-directed"]).unwrap()),
        None
    );
    assert_eq!(g.reference_key(), multiple(&[]).unwrap().reference_key());
}

/// A guided scene rebuilt alike shares its radiance guide's table; another world gets its own;
/// the guide's and the lobe's settings are range-checked.
#[test]
fn guide_tables_are_shared_alike_and_settings_checked() {
    let small = "render.guide.resolution=[4, 6, 8, 3]";
    let g = multiple(&["render.estimator=guided", small]).unwrap();
    // A rebuilt scene (another seed) shares the table instead of building it again.
    let same = |a: &Scene, b: &Scene| match (&a.integrator, &b.integrator) {
        (Integrator::Multiple(x), Integrator::Multiple(y)) => {
            std::sync::Arc::ptr_eq(&x.guide.as_ref().unwrap().table, &y.guide.as_ref().unwrap().table)
        }
        _ => false,
    };
    assert!(same(&g, &g.with_seed_and_spp(9, 4)));
    // A sweep's step (the star moved, another camera) shares it too; another atmosphere or
    // another set of lights gets its own (a table of another world would mislead the
    // sampling, and one with fewer lights than the world would be indexed past its end).
    let moved = g
        .edit(|d| {
            d.star.elevation_deg = Some(-9.0);
            d.camera.kind = CameraKind::Fisheye;
        })
        .unwrap();
    assert!(same(&g, &moved));
    let hazier = g.edit(|d| d.atmosphere.top_altitude_m = Some(80_000.0)).unwrap();
    assert!(!same(&g, &hazier));
    let two = g
        .edit(|d| {
            d.light = vec![LightSection {
                kind: LightKind::Moon,
                elevation_deg: Some(30.0),
                azimuth_deg: Some(180.0),
                ..Default::default()
            }]
        })
        .unwrap();
    assert_eq!(two.world.lights().len(), 2);
    assert!(!same(&g, &two));
    for (set, key, allowed) in [
        ("render.guide.fraction=1.0", "render.guide.fraction", "[0, 1)"),
        (
            "render.guide.fraction_broad=1.0",
            "render.guide.fraction_broad",
            "[0, 1)",
        ),
        (
            "render.guide.resolution=[1, 6, 8, 3]",
            "render.guide.resolution",
            "2–128",
        ),
        (
            "render.guide.resolution=[4, 6, 7, 3]",
            "render.guide.resolution",
            "even",
        ),
        (
            "render.guide.resolution=[4, 6, 8, 0]",
            "render.guide.resolution",
            "1–128",
        ),
        ("render.guide.orders=0", "render.guide.orders", "1–4"),
        ("render.guide.orders=5", "render.guide.orders", "1–4"),
        (
            "render.guide.distance_fraction=1.0",
            "render.guide.distance_fraction",
            "[0, 1)",
        ),
        (
            "render.guide.distance_fraction=-0.1",
            "render.guide.distance_fraction",
            "[0, 1)",
        ),
    ] {
        let e = multiple(&["render.estimator=guided", set]).unwrap_err().0;
        assert!(e.contains(key) && e.contains(allowed), "{set}: {e}");
    }
    let e = multiple(&[
        "render.experimental.estimator=twilight",
        "render.guide.fraction=0.75",
        small,
    ])
    .unwrap_err()
    .0;
    assert!(e.contains("render.guide.fraction") && e.contains("below 0.7"), "{e}");
    for (set, key) in [
        (
            "render.experimental.star_directed_fraction=1.0",
            "render.experimental.star_directed_fraction",
        ),
        (
            "render.experimental.star_directed_fraction=-0.1",
            "render.experimental.star_directed_fraction",
        ),
        (
            "render.experimental.star_directed_g=1.0",
            "render.experimental.star_directed_g",
        ),
        (
            "render.experimental.star_directed_g=-0.5",
            "render.experimental.star_directed_g",
        ),
    ] {
        let e = multiple(&[set]).unwrap_err().0;
        assert!(e.contains(key) && e.contains("[0, 1)"), "{set}: {e}");
    }
}

/// The built-in scene without `star.elevation_deg` and `star.azimuth_deg`, plus `extra`.
fn dated_scene(extra: &str) -> String {
    let star_keys = |l: &&str| !l.starts_with("elevation_deg") && !l.starts_with("azimuth_deg");
    let mut text: String = DEFAULT_SCENE
        .lines()
        .filter(star_keys)
        .map(|l| format!("{l}\n"))
        .collect();
    text.push_str(extra);
    text
}

/// The SPA paper's site and instant (NREL TP-560-34302, Table A5.1: 2003-10-17 12:30:30 at
/// −7 h = 19:30:30 UTC; Golden CO).
const SPA_SITE: &str = "[site]\nlatitude_deg = 39.742476\nlongitude_deg = -105.1786\naltitude_m = 1830.14\n";

#[test]
fn time_and_site_place_the_star() {
    // Refraction off: the paper's unrefracted topocentric elevation e0 = 39.872046° and
    // azimuth 194.34024° (Table A5.1), within 0.001°.
    let text = dated_scene(&format!(
        "[time]\nutc = \"2003-10-17T19:30:30Z\"\n{SPA_SITE}refraction = false\n"
    ));
    let s = Scene::from_str("dated.toml", &text, &[]).unwrap();
    let p = s.sun_position().unwrap();
    assert!((p.elevation_deg - 39.872046).abs() < 1e-3, "{p:?}");
    assert!((p.azimuth_deg - 194.34024).abs() < 1e-3, "{p:?}");
    let d = s.star().direction();
    assert!((d.z.asin().to_degrees() - 39.872046).abs() < 1e-3, "{d:?}");
    // The compass azimuth is the star's azimuth (from +x towards +y), and the camera's
    // heading stays relative to it: heading 0 looks at the star.
    assert!(
        (d.y.atan2(d.x).to_degrees().rem_euclid(360.0) - 194.34024).abs() < 1e-3,
        "{d:?}"
    );
    let v = s.view_direction(0.0, 0.0);
    assert!((v.y.atan2(v.x) - d.y.atan2(d.x)).abs() < 1e-12);
    let meta = crate::render::image_metadata(&s, 0.0);
    let (_, text_meta) = meta.iter().find(|(k, _)| *k == "sun_position").unwrap();
    assert!(
        text_meta.starts_with("elevation 39.87")
            && text_meta.contains("azimuth 194.34")
            && text_meta.contains("refraction off")
            && text_meta.contains("2003-10-17T19:30:30Z"),
        "{text_meta}"
    );
    // The same instant with an offset, as an unquoted TOML datetime and as `--set`; refraction
    // on by default adds the standard atmosphere's 0.0199° (Sæmundsson at e0 = 39.87°:
    // 1.02′/tan(40.08°) × 1013.25/1010 × 283/288 = 1.193′).
    let text = dated_scene(&format!("[time]\nutc = 2003-10-17T12:30:30-07:00\n{SPA_SITE}"));
    let r = Scene::from_str("dated.toml", &text, &[])
        .unwrap()
        .sun_position()
        .unwrap();
    assert!((r.elevation_deg - 39.872046 - 0.0199).abs() < 1e-3, "{r:?}");
    let set = Scene::from_str("dated.toml", &text, &["time.utc=2003-10-17T19:30:30Z".into()]).unwrap();
    assert_eq!(set.sun_position(), Some(r));
    // Without [time] nothing changes: the scene's own star, no sun_position, TOML as before.
    let plain = Scene::from_str("s.toml", DEFAULT_SCENE, &[]).unwrap();
    assert_eq!(plain.sun_position(), None);
    assert!(plain.to_toml().contains("elevation_deg = -5.711") && !plain.to_toml().contains("[site]"));
    let with_site = Scene::from_str("s.toml", &format!("{DEFAULT_SCENE}{SPA_SITE}"), &[]).unwrap();
    assert_eq!(with_site.star().direction(), plain.star().direction());
    // The dated scene's TOML loads back to the same star.
    let again = Scene::from_str("again.toml", &set.to_toml(), &[]).unwrap();
    assert_eq!(again.sun_position(), Some(r));
}

#[test]
fn bad_time_and_site_name_the_key() {
    let dated = dated_scene(&format!("[time]\nutc = \"2026-12-13T15:30:00Z\"\n{SPA_SITE}"));
    let cases: [(&str, &[&str]); 6] = [
        (
            "time.utc=2026-13-01T00:00:00Z",
            &["time.utc", "\"2026-13-01T00:00:00Z\"", "2026-12-13T15:30:00Z"],
        ),
        ("time.utc=yesterday", &["time.utc", "\"yesterday\"", "RFC 3339"]),
        ("site.latitude_deg=95", &["site.latitude_deg", "95", "[-90, 90]"]),
        (
            "site.longitude_deg=-200",
            &["site.longitude_deg", "-200", "[-180, 180]"],
        ),
        ("site.altitude_m=20000", &["site.altitude_m", "20000", "[-500, 10000]"]),
        ("site.refraction=1", &["refraction", "invalid type"]),
    ];
    for (set, wants) in cases {
        let e = Scene::from_str("scene.toml", &dated, &[set.to_string()]).unwrap_err().0;
        assert!(e.starts_with("scene.toml:") && !e.contains('\n'), "{e}");
        for w in wants {
            assert!(e.contains(w), "{set}: message {e:?} lacks {w:?}");
        }
    }
    // A bad [site] is refused without [time] too.
    let e = Scene::from_str(
        "s.toml",
        &format!("{DEFAULT_SCENE}{SPA_SITE}"),
        &["site.latitude_deg=95".into()],
    )
    .unwrap_err()
    .0;
    assert!(e.contains("site.latitude_deg = 95"), "{e}");
    // time.utc with either star key: one line naming both.
    for key in ["star.elevation_deg=-3", "star.azimuth_deg=10"] {
        let e = Scene::from_str("scene.toml", &dated, &[key.into()]).unwrap_err().0;
        let star_key = key.split('=').next().unwrap();
        assert!(
            e.contains(star_key) && e.contains("time.utc") && !e.contains('\n'),
            "{e}"
        );
    }
    // [time] without [site].
    let e = Scene::from_str(
        "scene.toml",
        &dated_scene("[time]\nutc = \"2026-12-13T15:30:00Z\"\n"),
        &[],
    )
    .unwrap_err()
    .0;
    assert!(e.contains("time.utc") && e.contains("[site]"), "{e}");
}

/// `[[light]]`, `[night]` and `emission` keys: each bad value names the key, the value and
/// what is allowed (or what is missing).
#[test]
fn bad_lights_night_and_emission_name_the_key() {
    let moon = "light=[{kind=\"moon\",elevation_deg=30.0}]";
    let cases: [(Vec<&str>, &[&str]); 12] = [
        (
            vec!["light=[{azimuth_deg=10.0}]"],
            &["light.0.elevation_deg", "missing"],
        ),
        (
            vec!["light=[{elevation_deg=95.0}]"],
            &["light.0.elevation_deg = 95", "-90 and 90"],
        ),
        (
            vec!["light=[{elevation_deg=5.0,angular_radius_deg=0.0}]"],
            &["light.0.angular_radius_deg = 0", "(0, 10]"],
        ),
        (
            vec!["light=[{elevation_deg=5.0,irradiance_scale=-1.0}]"],
            &["light.0.irradiance_scale = -1", "[0, 1e6]"],
        ),
        (
            vec!["light=[{elevation_deg=5.0,phase_angle_deg=10.0}]"],
            &["light.0.phase_angle_deg", "only for kind = \"moon\""],
        ),
        (
            vec![moon, "light.0.phase_angle_deg=200"],
            &["light.0.phase_angle_deg = 200", "[0, 180]"],
        ),
        (
            vec![moon, "light.0.distance_km=1000"],
            &["light.0.distance_km = 1000", "350000, 410000"],
        ),
        (
            vec![moon, "light.0.irradiance=\"unit\""],
            &["light.0.irradiance", "only for kind = \"star\""],
        ),
        (
            vec!["light=[{kind=\"planet\",elevation_deg=5.0}]"],
            &["unknown variant", "planet"],
        ),
        (
            vec!["light=[{elevation_deg=1.0},{elevation_deg=2.0},{elevation_deg=3.0},{elevation_deg=4.0}]"],
            &["light = 4 tables", "at most 4 lights"],
        ),
        (
            vec!["night.airglow_scale=-2"],
            &["night.airglow_scale = -2", "[0, 100]"],
        ),
        (
            vec!["night.background_v_mag_arcsec2=40"],
            &["night.background_v_mag_arcsec2 = 40", "[15, 30]"],
        ),
    ];
    for (sets, wants) in cases {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let e = Scene::from_str("scene.toml", DEFAULT_SCENE, &sets).unwrap_err().0;
        assert!(e.starts_with("scene.toml:"), "{e}");
        for w in wants {
            assert!(e.contains(w), "{sets:?}: message {e:?} lacks {w:?}");
        }
    }
    // Airglow needs the atmosphere to reach its layers; emission values are checked.
    let e = Scene::from_str("scene.toml", DEFAULT_SCENE, &["night.airglow=true".into()])
        .unwrap_err()
        .0;
    assert!(e.contains("night.airglow") && e.contains("320000"), "{e}");
    let e = Scene::from_str(
        "scene.toml",
        DEFAULT_SCENE,
        &["atmosphere.constituent.0.emission={lines=[{wavelength_nm=557.7,rayleigh=-5.0}]}".into()],
    )
    .unwrap_err()
    .0;
    assert!(
        e.contains("atmosphere.constituent.0.emission.lines[0].rayleigh = -5"),
        "{e}"
    );
}

/// A Moon without a date: its phase angle from the elongation to `[star]` (180° − elongation),
/// its disk from its distance (0.259° at the mean distance), its spectrum the Sun's dimmed by
/// the phase law; with `[time]` and `[site]` it is placed by its ephemeris, and its keys for
/// the position are refused.
#[test]
fn the_moon_is_placed_and_dimmed() {
    let s = Scene::from_str(
        "moon.toml",
        DEFAULT_SCENE,
        &[
            "star.elevation_deg=-20".into(),
            "light=[{kind=\"moon\",elevation_deg=30.0,azimuth_deg=180.0}]".into(),
        ],
    )
    .unwrap();
    let moon = s.world.lights()[1];
    // The Sun 20° below the opposite horizon: elongation 150° + 20° = 170°, phase angle 10°,
    // 0.26 + 4e-5 mag below full.
    let full = crate::astro::moon_spectrum_factors(0.0, crate::astro::MEAN_DISTANCE_KM).0;
    let expected = crate::astro::moon_spectrum_factors(10.0, crate::astro::MEAN_DISTANCE_KM).0;
    let ratio = moon.irradiance(550.0) / crate::spectral::table::solar_irradiance(550.0);
    assert!((ratio / expected - 1.0).abs() < 1e-3, "{ratio} vs {expected}");
    assert!((-2.5 * (expected / full).log10() - (0.026 * 10.0 + 4e-9 * 1e4)).abs() < 1e-9);
    assert!((moon.angular_radius().to_degrees() - 0.259).abs() < 1e-3);
    assert!((moon.direction().z - 30f64.to_radians().sin()).abs() < 1e-12);
    // Redder than the Sun.
    let red = moon.irradiance(650.0) / crate::spectral::table::solar_irradiance(650.0);
    let blue = moon.irradiance(450.0) / crate::spectral::table::solar_irradiance(450.0);
    assert!(red > 1.2 * blue, "{red} {blue}");

    // Dated: the ephemeris places it (Vienna, 2026-12-13 20:00 UTC).
    let text = dated_scene(
        "[time]\nutc = \"2026-12-13T20:00:00Z\"\n[site]\nlatitude_deg = 48.21\nlongitude_deg = 16.37\n\
         [[light]]\nkind = \"moon\"\n",
    );
    let d = Scene::from_str("dated.toml", &text, &[]).unwrap();
    let site = crate::astro::Site::new(48.21, 16.37, 0.0).unwrap();
    let t = crate::astro::parse_utc("2026-12-13T20:00:00Z").unwrap();
    let p = crate::astro::try_moon_position(t, &site, true).unwrap();
    let m = d.world.lights()[1].direction();
    assert!((m.z.asin().to_degrees() - p.elevation_deg).abs() < 1e-9, "{m:?} {p:?}");
    assert!((m.y.atan2(m.x).to_degrees().rem_euclid(360.0) - p.azimuth_deg).abs() < 1e-9);
    let e = Scene::from_str("dated.toml", &format!("{text}elevation_deg = 10.0\n"), &[])
        .unwrap_err()
        .0;
    assert!(e.contains("light.0.elevation_deg and time.utc"), "{e}");
}

/// `render.estimator = "auto"` (the default) is the guided estimator where the planet's
/// shadow covers the camera's sky and the baseline where it does not: fig8's atmosphere by
/// day, at sunset and 2° below the horizon gets the baseline, from 3.5° below the guided one
/// (and far below, where only the twilight lights the sky); the night scenes, whose own light
/// (airglow, the background) outshines a star more than 18° down, the baseline; twilight under a
/// rising Moon the guided one (the Sun, by far the brighter light, decides). An explicit choice
/// is kept.
#[test]
fn auto_guides_where_the_shadow_covers_the_sky() {
    use crate::integrator::Estimator::{Baseline, Guided};
    let estimator = |path: &str, o: &[&str]| {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        match Scene::load(Some(std::path::Path::new(path)), &o).unwrap().integrator {
            Integrator::Multiple(m) => m.estimator(),
            Integrator::Single(_) => panic!("single"),
        }
    };
    let fig8 = Scene::load(Some(std::path::Path::new("scenes/fig8.toml")), &[]).unwrap();
    for (star, want) in [
        (30.0, Baseline),
        (0.0, Baseline),
        (-2.0, Baseline),
        (-3.5, Guided),
        (-5.711, Guided),
        (-12.0, Guided),
        (-40.0, Guided),
    ] {
        let moved = fig8.edit(|d| d.star.elevation_deg = Some(star)).unwrap();
        match moved.integrator {
            Integrator::Multiple(m) => assert_eq!(m.estimator(), want, "fig8 at {star}°"),
            Integrator::Single(_) => panic!("single"),
        }
    }
    assert_eq!(estimator("scenes/night-dark.toml", &[]), Baseline);
    assert_eq!(estimator("scenes/night-moon.toml", &[]), Baseline);
    assert_eq!(estimator("scenes/night-dark.toml", &["star.elevation_deg=-12"]), Guided);
    assert_eq!(
        estimator("scenes/twilight-moonrise.toml", &["render.estimator=auto"]),
        Guided
    );
    assert_eq!(estimator("scenes/full-day.toml", &[]), Baseline);
    assert_eq!(estimator("scenes/full-day.toml", &["render.estimator=guided"]), Guided);
    assert_eq!(estimator("scenes/fig8.toml", &["render.estimator=baseline"]), Baseline);
}

/// The old key names are accepted, each with one warning naming the old and the new key, and
/// give the scene of the new names; an old key beside its new one is an error.
#[test]
fn old_key_names_give_the_same_scene_with_a_warning() {
    let old = [
        "render.integrator=multiple",
        "render.sampler=nds",
        "render.mis=hero",
        "render.pixel_sampler=independent",
        "render.light_mis=false",
        "render.ms_estimator=twilight",
        "render.star_directed_fraction=0.2",
        "render.star_directed_g=0.8",
        "render.guide_fraction=0.5",
        "render.guide_fraction_broad=0.8",
        "render.guide_distance_fraction=0.6",
        "render.guide_orders=2",
        "render.guide_resolution=[4, 6, 8, 3]",
        "render.guide_split=4",
        "render.guide_roulette=false",
        "render.guide_product_nee=false",
        "render.guide_max_depth=7",
    ];
    let new = [
        "render.integrator=multiple",
        "render.distance=nds",
        "render.experimental.hero_mis=hero",
        "render.experimental.random_numbers=independent",
        "render.experimental.light_mis=false",
        "render.experimental.estimator=twilight",
        "render.experimental.star_directed_fraction=0.2",
        "render.experimental.star_directed_g=0.8",
        "render.guide.fraction=0.5",
        "render.guide.fraction_broad=0.8",
        "render.guide.distance_fraction=0.6",
        "render.guide.orders=2",
        "render.guide.resolution=[4, 6, 8, 3]",
        "render.guide.split=4",
        "render.guide.roulette=false",
        "render.guide.product_nee=false",
        "render.guide.max_depth=7",
    ];
    let strings = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let a = Scene::load(None, &strings(&old)).unwrap();
    let b = Scene::load(None, &strings(&new)).unwrap();
    assert_eq!(a.to_toml(), b.to_toml());
    assert_eq!(a.integrator, b.integrator);
    assert_eq!(a.render, b.render);
    assert!(b.warnings().is_empty(), "{:?}", b.warnings());
    let w = a.warnings();
    assert_eq!(w.len(), old.len() - 1, "{w:?}");
    assert!(
        w.contains(&"render.sampler is deprecated; use render.distance".to_string()),
        "{w:?}"
    );
    assert!(
        w.contains(&"render.ms_estimator is deprecated; use render.experimental.estimator".to_string()),
        "{w:?}"
    );
    // The same in a file's text, and the old `ms_estimator` choosing a user estimator again.
    let text = DEFAULT_SCENE.replace("distance = \"shadow-aware\"", "sampler = \"nds\"");
    assert_ne!(text, DEFAULT_SCENE);
    let f = Scene::from_str("old.toml", &text, &[]).unwrap();
    assert_eq!(f.integrator.sampler(), DistanceSamplerKind::Nds);
    assert_eq!(
        f.warnings(),
        vec!["render.sampler is deprecated; use render.distance".to_string()]
    );
    let back = a.with_changes(&[], &["render.ms_estimator=baseline".into()]).unwrap();
    match &back.integrator {
        Integrator::Multiple(m) => assert_eq!(m.estimator(), crate::integrator::Estimator::Baseline),
        Integrator::Single(_) => panic!("single"),
    }
    let both = DEFAULT_SCENE.replace("[render]\n", "[render]\nsampler = \"nds\"\n");
    let e = Scene::from_str("both.toml", &both, &[]).unwrap_err().0;
    assert!(e.contains("render.sampler and render.distance"), "{e}");
}

/// The radiance guide is keyed on what its table depends on: another camera, another star
/// direction or other sampling settings share it; another ground albedo does not.
#[test]
fn the_guide_key_ignores_the_camera_and_the_star_direction() {
    let base = Scene::load(Some(std::path::Path::new("scenes/twilight-12.toml")), &[]).unwrap();
    let key = |s: &Scene| guide_key(&s.world);
    let moved = base
        .edit(|d| {
            d.star.elevation_deg = Some(-9.0);
            d.star.azimuth_deg = Some(40.0);
            d.camera.altitude_m = 500.0;
            d.render.spp = 3;
        })
        .unwrap();
    assert_eq!(key(&base), key(&moved));
    let albedo = base.edit(|d| d.planet.ground_albedo = Some(0.1)).unwrap();
    assert_ne!(key(&base), key(&albedo));
    let unit = base
        .edit(|d| d.star.irradiance = crate::light::Irradiance::Unit)
        .unwrap();
    assert_ne!(key(&base), key(&unit));
}

/// `render.estimator` offers the user's estimators; the two ablation-only ones are refused
/// there with a pointer to `render.experimental.estimator`, which takes precedence.
#[test]
fn dominated_estimators_are_fenced_in_experimental() {
    for (set, e) in [
        ("render.estimator=twilight", "twilight"),
        ("render.estimator=star-directed", "star-directed"),
    ] {
        let err = multiple(&[set]).unwrap_err().0;
        assert!(
            err.contains("render.experimental.estimator") && err.contains(e),
            "{err}"
        );
    }
    let s = multiple(&["render.estimator=guided", "render.experimental.estimator=star-directed"]).unwrap();
    match &s.integrator {
        Integrator::Multiple(m) => assert_eq!(m.estimator(), crate::integrator::Estimator::StarDirected),
        Integrator::Single(_) => panic!("single"),
    }
}
