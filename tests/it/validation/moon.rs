//! `dusk::astro::moon` against published values.
//!
//! Sources, each quoted where it is used:
//! * J. Meeus, *Astronomical Algorithms*, 2nd ed. (1998): Example 47.a (the Moon, 1992 April
//!   12, 0h TD), Example 48.a (its illuminated fraction), Example 40.a (parallax of Mars from
//!   Palomar);
//! * JPL Horizons airless apparent topocentric elevations of the Moon (DE44x) at Jakarta
//!   (−6.2°, 106.8°) and latitude 60° (60°, 0°), sea level, at fixed TT epochs 2020–2025, and
//!   Skyfield 1.54 with DE440s at Mecca (21.4°, 39.8°) and latitude 45° (45°, 0°), with the
//!   IERS ΔT of each epoch, as committed in the test fixture `tests/test_ephemeris_oracle.c`
//!   (tables `HORIZONS_TOPO_JAKARTA`, `HORIZONS_TOPO_HIGH60`, `SKY_TOPO_MECCA`,
//!   `SKY_TOPO_MID45`, `SKY_DELTA_T`) of a public Hijri-calendar library (retrieved 2026-08-07
//!   per its notes);
//! * JPL Horizons (DE431mx) refracted apparent topocentric azimuth of the Moon from Boston
//!   (42.3567°, −71.0569°, 0 m), 2018-Mar-07, as quoted in a public Horizons-parser test;
//! * JPL Horizons (DE441) geocentric Sun–target–observer angles of the Moon, 2026-Jan-21…26,
//!   as quoted in a public repository's comment block;
//! * Krisciunas & Schaefer (1991), PASP 103, 1033, eq. 20 (the phase law).

use chrono::{DateTime, Duration, TimeZone, Utc};
use dusk::astro::moon::{
    self, MEAN_DISTANCE_KM, REDDENING_PIVOT_NM, REDDENING_SLOPE_PER_NM, SUN_V_MAG, moon_geocentric,
    moon_irradiance_ratio, moon_position_jd, moon_spectrum_factors, try_moon_geocentric, try_moon_position,
};
use dusk::astro::{Site, delta_t_s, parse_utc, refraction_deg};
use dusk::photometry::{V_ZERO_POINT, integrate_visible, v_band, v_mean_of};
use dusk::spectral::table::solar_irradiance;

fn utc(s: &str) -> DateTime<Utc> {
    parse_utc(s).unwrap()
}

/// A UTC instant from a Julian Day (UT).
fn from_jd(jd: f64) -> DateTime<Utc> {
    let ms = ((jd - 2_440_587.5) * 86_400_000.0).round() as i64;
    Utc.timestamp_millis_opt(ms).unwrap()
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

#[test]
fn meeus_example_47a_geocentric_moon() {
    // 1992 April 12, 0h TD = JDE 2448724.5. Meeus prints λ = 133.162655° (mean equinox of
    // date), β = −3.229126°, Δ = 368 409.7 km; Δψ = +0.004610° makes the apparent
    // λ = 133.167265°; ε = 23.440636°; α = 134.688470°, δ = 13.768368°.
    let g = moon_geocentric(2_448_724.5);
    let errs = [
        (g.mean_longitude_deg - 133.162_655).abs(),
        (g.latitude_deg + 3.229_126).abs(),
        (g.longitude_deg - 133.167_265).abs(),
        (g.true_obliquity_deg - 23.440_636).abs(),
        (g.right_ascension_deg - 134.688_470).abs(),
        (g.declination_deg - 13.768_368).abs(),
    ];
    eprintln!(
        "47.a errors (deg): λ, β, λ_app, ε, α, δ = {errs:?}; Δ {:.3} km",
        g.distance_km - 368_409.7
    );
    // The series: to a few units of its last digit (1e-6°) in λ and β.
    assert!(errs[0] < 1e-6 && errs[1] < 1e-6, "{g:?}");
    assert!((g.distance_km - 368_409.7).abs() < 0.1, "{}", g.distance_km);
    // Nutation from the 18 largest terms: well inside 0.001°.
    assert!(errs[2] < 2e-5 && errs[3] < 2e-5, "{g:?}");
    assert!(errs[4] < 1e-5 && errs[5] < 1e-5, "{g:?}");
}

#[test]
fn meeus_example_48a_phase() {
    // Meeus Example 48.a, 1992 April 12 0h TD: with the Sun at α₀ = 20.6579°, δ₀ = 8.6964°,
    // R = 149 971 520 km, i = 69.0756° and k = 0.6786.
    let g = moon_geocentric(2_448_724.5);
    let i = moon::phase_angle_deg(
        g.right_ascension_deg,
        g.declination_deg,
        g.distance_km,
        20.6579,
        8.6964,
        149_971_520.0,
    );
    let k = moon::illuminated_fraction(i);
    eprintln!("48.a (Meeus's Sun): i = {i:.4}° (err {:.1e}), k = {k:.4}", i - 69.0756);
    assert!((i - 69.0756).abs() < 0.002 && (k - 0.6786).abs() < 0.0002, "{i} {k}");
    // The same instant from UTC with the module's ΔT and SPA's Sun.
    let t = from_jd(2_448_724.5) - Duration::milliseconds((delta_t_s(from_jd(2_448_724.5)).unwrap() * 1e3) as i64);
    let (g2, i2) = try_moon_geocentric(t).unwrap();
    let k2 = moon::illuminated_fraction(i2);
    eprintln!("48.a (SPA Sun): i = {i2:.4}° (err {:.1e}), k = {k2:.4}", i2 - 69.0756);
    assert!((i2 - 69.0756).abs() < 0.1 && (k2 - 0.6786).abs() < 0.002, "{i2} {k2}");
    assert!((g2.right_ascension_deg - 134.688_470).abs() < 1e-3, "{g2:?}");
}

#[test]
fn meeus_example_40a_parallax() {
    // Palomar: φ = +33°21′22″, 1706 m: ρ sin φ′ = 0.546861, ρ cos φ′ = 0.836339. Mars at
    // α = 339.530208°, δ = −15.771083°, Δ = 0.37276 au, hour angle H = 288.7958°:
    // α′ = α + 1.29 s = 339.535583°, δ′ = −15°46′30.0″ = −15.775000°.
    let site = Site::new(33.0 + 21.0 / 60.0 + 22.0 / 3600.0, -116.8625, 1706.0).unwrap();
    let (rs, rc) = moon::geocentric_site_terms(&site);
    assert!(
        (rs - 0.546_861).abs() < 2e-6 && (rc - 0.836_339).abs() < 2e-6,
        "{rs} {rc}"
    );
    let (ra, dec, _) = moon::topocentric_equatorial(339.530_208, -15.771_083, 0.37276 * moon::AU_KM, 288.7958, &site);
    eprintln!("40.a errors: α′ {:.1e}°, δ′ {:.1e}°", ra - 339.535_583, dec + 15.775);
    assert!(
        (ra - 339.535_583).abs() < 5e-5 && (dec + 15.775).abs() < 5e-5,
        "{ra} {dec}"
    );
}

/// `(jd_tt, elevation)` rows of the fixture, 2020–2025 (UT1 known there).
#[rustfmt::skip]
const HORIZONS_JAKARTA: [(f64, f64); 20] = [
    (2458853.5, -86.611709), (2458931.7, 82.682774), (2459044.2, -10.157960),
    (2459122.9, -3.926439), (2459201.3, -60.618915), (2459318.6, 26.811896),
    (2459407.1, -31.951995), (2459502.8, 5.892524), (2459613.4, -43.005674),
    (2459688.2, 60.679984), (2459777.9, -66.482372), (2459860.5, -39.029630),
    (2459955.1, 5.928681), (2460048.7, 17.911560), (2460133.3, 61.461577),
    (2460229.6, 74.053515), (2460322.4, -36.863375), (2460451.8, -25.552503),
    (2460577.2, 9.681605), (2460699.5, 71.533711),
];
#[rustfmt::skip]
const HORIZONS_HIGH60: [(f64, f64); 20] = [
    (2458853.5, 16.027865), (2458931.7, -13.087502), (2459044.2, -20.782715),
    (2459122.9, -36.450266), (2459201.3, -8.059234), (2459318.6, -15.475172),
    (2459407.1, 50.679424), (2459502.8, -49.535635), (2459613.4, -26.103422),
    (2459688.2, -38.104758), (2459777.9, -10.077554), (2459860.5, 19.121654),
    (2459955.1, -14.539826), (2460048.7, 0.176695), (2460133.3, -29.811329),
    (2460229.6, -6.688829), (2460322.4, -34.585092), (2460451.8, -35.086032),
    (2460577.2, -3.110602), (2460699.5, -31.798232),
];
/// Skyfield: `(jd_tt, elevation, elongation from the geocentric Sun)`.
#[rustfmt::skip]
const SKYFIELD_MECCA: [(f64, f64, f64); 20] = [
    (2458853.5, -16.3240946, 108.8799340), (2458931.7, 23.1242996, 13.6253519),
    (2459044.2, -58.6560203, 82.1063464), (2459122.9, -67.6190975, 163.0147428),
    (2459201.3, -20.8848655, 40.1765965), (2459318.6, -27.0546116, 22.4664899),
    (2459407.1, 39.2647754, 17.6792265), (2459502.8, -64.1279465, 117.4902792),
    (2459613.4, -66.8969802, 22.4059436), (2459688.2, -10.9582824, 153.3998596),
    (2459777.9, -42.0420657, 130.2387855), (2459860.5, 20.9025474, 154.7858254),
    (2459955.1, -41.8269745, 139.7005545), (2460048.7, 43.4399389, 79.5051455),
    (2460133.3, -9.0253236, 118.9784455), (2460229.6, 15.5024440, 28.7919656),
    (2460322.4, -71.7904414, 19.5326851), (2460451.8, -82.0483122, 153.5633460),
    (2460577.2, -29.1230198, 102.9869391), (2460699.5, 6.2841576, 65.7208140),
];
#[rustfmt::skip]
const SKYFIELD_MID45: [(f64, f64, f64); 20] = [
    (2458853.5, 18.7855430, 108.9627942), (2458931.7, -13.7870749, 13.8592911),
    (2459044.2, -33.8639192, 82.6532008), (2459122.9, -49.4787814, 162.4227323),
    (2459201.3, 0.2297160, 40.3384518), (2459318.6, -29.9084542, 21.9012587),
    (2459407.1, 64.2972996, 18.2344553), (2459502.8, -63.3987265, 116.8534941),
    (2459613.4, -29.4708980, 22.0777854), (2459688.2, -44.2677226, 153.7573229),
    (2459777.9, -8.6302195, 130.3868544), (2459860.5, 32.6975508, 155.0414078),
    (2459955.1, -29.3031720, 140.1331414), (2460048.7, 12.9663543, 79.0831086),
    (2460133.3, -37.9326667, 119.4730406), (2460229.6, -12.8653977, 28.8291877),
    (2460322.4, -37.2118004, 19.2130770), (2460451.8, -42.5292543, 153.3020733),
    (2460577.2, -18.0612196, 103.5883998), (2460699.5, -32.0474879, 65.9110558),
];
/// TT − UT1 (s) at the same epochs (Skyfield's IERS data, from the same fixture).
#[rustfmt::skip]
const DELTA_T: [f64; 20] = [
    69.3630814, 69.4054885, 69.4104422, 69.3576225, 69.3628483, 69.3616458, 69.3394758,
    69.2887904, 69.2911019, 69.2827043, 69.2372800, 69.1875428, 69.2009568, 69.2130511,
    69.2152108, 69.1694982, 69.1757138, 69.2052242, 69.1268053, 69.1392032,
];

#[test]
fn topocentric_elevations_match_horizons_and_skyfield() {
    let sites = [
        (
            "Horizons, Jakarta",
            Site::new(-6.2, 106.8, 0.0).unwrap(),
            HORIZONS_JAKARTA.map(|(j, e)| (j, e, f64::NAN)),
        ),
        (
            "Horizons, lat 60",
            Site::new(60.0, 0.0, 0.0).unwrap(),
            HORIZONS_HIGH60.map(|(j, e)| (j, e, f64::NAN)),
        ),
        ("Skyfield, Mecca", Site::new(21.4, 39.8, 0.0).unwrap(), SKYFIELD_MECCA),
        ("Skyfield, lat 45", Site::new(45.0, 0.0, 0.0).unwrap(), SKYFIELD_MID45),
    ];
    let mut worst: f64 = 0.0;
    for (name, site, rows) in &sites {
        let mut site_worst: f64 = 0.0;
        let mut elong_worst: f64 = 0.0;
        for (k, &(jd_tt, el_ref, elong_ref)) in rows.iter().enumerate() {
            let dt = DELTA_T[k];
            // UT1 read as UTC: the fixture's instants are TT with IERS ΔT.
            let p = moon_position_jd(jd_tt - dt / 86_400.0, dt, site, false).unwrap();
            let e = p.elevation_deg - el_ref;
            site_worst = site_worst.max(e.abs());
            assert!(
                e.abs() < 0.05,
                "{name}, JD_TT {jd_tt}: elevation {} vs {el_ref}",
                p.elevation_deg
            );
            if elong_ref.is_finite() {
                // Elongation ψ from the geocentric Sun; the phase angle seen from the observer is
                // atan2(R sin ψ, Δ − R cos ψ) (R = 1 au: its variation moves i by < 0.003°).
                let (r, d) = (moon::AU_KM, p.distance_km);
                let psi = elong_ref.to_radians();
                let i_ref = (r * psi.sin()).atan2(d - r * psi.cos()).to_degrees();
                let ei = p.phase_angle_deg - i_ref;
                elong_worst = elong_worst.max(ei.abs());
                assert!(
                    ei.abs() < 0.02,
                    "{name}, JD_TT {jd_tt}: phase {} vs {i_ref}",
                    p.phase_angle_deg
                );
            }
        }
        let phase = if rows[0].2.is_finite() {
            format!("{elong_worst:.4}°")
        } else {
            "not tabulated".to_string()
        };
        eprintln!(
            "{name}: {} rows, worst elevation error {site_worst:.4}°, worst phase-angle error {phase}",
            rows.len()
        );
        // The issue asks for 0.05°; the theory does 20 times better, and a slip in the
        // sidereal time, nutation or the Earth's flattening would show here.
        assert!(site_worst < 0.005, "{name}: {site_worst}");
        worst = worst.max(site_worst);
    }
    assert!(worst > 0.0);
}

#[test]
fn topocentric_azimuth_matches_horizons_boston() {
    // Horizons (DE431mx), Boston 42.3567° N, 71.0569° W, sea level, refracted apparent:
    //   2018-Mar-07 14:56 UT  Az 254.6904  El −4.8278
    //   2018-Mar-07 15:01 UT  Az 255.4781  El −5.6978
    // Only the azimuth is compared: the Moon is ~5.5° below the horizon, where Horizons'
    // refraction model still adds ~0.65° and the module's (SPA's, cut off at −0.83°) adds
    // nothing; refraction leaves the azimuth alone.
    let site = Site::new(42.3567, -71.0569, 0.0).unwrap();
    for (t, az_ref) in [("2018-03-07T14:56:00Z", 254.6904), ("2018-03-07T15:01:00Z", 255.4781)] {
        let p = try_moon_position(utc(t), &site, true).unwrap();
        let da = angle_diff(p.azimuth_deg, az_ref);
        eprintln!("Boston {t}: azimuth error {da:.4}° (elevation {:.3}°)", p.elevation_deg);
        assert!(da.abs() < 0.05, "{t}: {p:?}");
        assert!(p.elevation_deg < -5.0 && p.refraction_deg == 0.0, "{t}: {p:?}");
    }
}

#[test]
fn geocentric_phase_angle_matches_horizons() {
    // Horizons (DE441), geocentric, S-T-O (Sun–target–observer angle), 2026 January.
    let rows = [
        ("2026-01-21T17:00:00Z", 146.0694),
        ("2026-01-22T17:00:00Z", 133.9178),
        ("2026-01-23T17:00:00Z", 121.5525),
        ("2026-01-24T17:00:00Z", 108.9815),
        ("2026-01-25T17:00:00Z", 96.2058),
        ("2026-01-26T05:00:00Z", 89.7417),
    ];
    let mut worst: f64 = 0.0;
    for (t, i_ref) in rows {
        let (_, i) = try_moon_geocentric(utc(t)).unwrap();
        worst = worst.max((i - i_ref).abs());
        assert!((i - i_ref).abs() < 0.1, "{t}: {i} vs {i_ref}");
    }
    eprintln!("Horizons S-T-O: worst phase-angle error {worst:.4}°");
    assert!(worst < 0.02, "{worst}");
}

#[test]
fn refraction_is_the_suns_formula() {
    // Find the Moon near the horizon (Jakarta, an evening in 2026) and compare.
    let site = Site::new(-6.2, 106.8, 0.0).unwrap();
    let t0 = utc("2026-03-01T00:00:00Z");
    let mut checked = 0;
    for k in 0..(48 * 6) {
        let t = t0 + Duration::minutes(10 * k);
        let geo = try_moon_position(t, &site, false).unwrap();
        let app = try_moon_position(t, &site, true).unwrap();
        assert!((app.elevation_deg - geo.elevation_deg - refraction_deg(geo.elevation_deg)).abs() < 1e-12);
        assert_eq!(app.azimuth_deg, geo.azimuth_deg);
        if (0.0..1.0).contains(&geo.elevation_deg) {
            assert!(app.refraction_deg > 0.3, "{app:?}");
            checked += 1;
        }
    }
    assert!(checked > 0);
}

#[test]
fn sun_v_magnitude_and_reddening_pivot_of_the_crates_spectrum() {
    let v_sun = -2.5 * (v_mean_of(solar_irradiance) / V_ZERO_POINT).log10();
    eprintln!("Sun's V = {v_sun:.4}");
    assert!((v_sun - SUN_V_MAG).abs() < 0.01, "{v_sun}");
    let w = integrate_visible(|l| v_band(l) * solar_irradiance(l));
    let pivot = integrate_visible(|l| l * v_band(l) * solar_irradiance(l)) / w;
    eprintln!("V-weighted solar mean wavelength = {pivot:.3} nm");
    assert!((pivot - REDDENING_PIVOT_NM).abs() < 0.5, "{pivot}");
}

/// The Moon's V magnitude from the spectrum `ratio × E_☉` through the V band.
fn v_of_moon(phase: f64, distance: f64) -> f64 {
    -2.5 * (v_mean_of(|l| solar_irradiance(l) * moon_irradiance_ratio(phase, distance, l)) / V_ZERO_POINT).log10()
}

#[test]
fn full_moon_irradiance() {
    let moon_v =
        integrate_visible(|l| v_band(l) * solar_irradiance(l) * moon_irradiance_ratio(0.0, MEAN_DISTANCE_KM, l));
    let sun_v = integrate_visible(|l| v_band(l) * solar_irradiance(l));
    let ratio = moon_v / sun_v;
    eprintln!(
        "full Moon / Sun over V = {ratio:.4e}; V = {:.4}",
        v_of_moon(0.0, MEAN_DISTANCE_KM)
    );
    assert!((2e-6..3e-6).contains(&ratio), "{ratio}");
    assert!(
        (ratio / 10f64.powf(-0.4 * (-12.73 + 26.76)) - 1.0).abs() < 0.01,
        "{ratio}"
    );
    assert!((v_of_moon(0.0, MEAN_DISTANCE_KM) + 12.73).abs() < 0.01);
    // Half Moon: 0.026·90 + 4e-9·90⁴ = 2.602 mag fainter.
    let dv = v_of_moon(90.0, MEAN_DISTANCE_KM) - v_of_moon(0.0, MEAN_DISTANCE_KM);
    assert!((dv - 2.602).abs() < 0.005, "{dv}");
    // Phase law is symmetric in α; inverse square in distance.
    assert_eq!(moon::moon_v_magnitude(-40.0, 4e5), moon::moon_v_magnitude(40.0, 4e5));
    let near = moon_irradiance_ratio(0.0, 356_500.0, 550.0) / moon_irradiance_ratio(0.0, MEAN_DISTANCE_KM, 550.0);
    assert!(
        (near - (MEAN_DISTANCE_KM / 356_500.0f64).powi(2)).abs() < 1e-12,
        "{near}"
    );
}

#[test]
fn the_moon_is_redder_than_the_sun() {
    let r = |l| moon_irradiance_ratio(0.0, MEAN_DISTANCE_KM, l);
    assert!(r(450.0) < r(550.0) && r(550.0) < r(650.0));
    let r450_650 = r(450.0) / r(650.0);
    eprintln!("ratio(450)/ratio(650) = {r450_650:.4}");
    assert!((0.6..0.8).contains(&r450_650), "{r450_650}");
    // B − V excess at the Johnson effective wavelengths (B 440 nm, V 550 nm; Bessell 1990):
    // Lane & Irvine / Allen give 0.92 − 0.65 = 0.27 mag.
    let excess = -2.5 * (r(440.0) / r(550.0)).log10();
    eprintln!("B − V excess over the Sun ≈ {excess:.3} mag");
    assert!((0.2..0.3).contains(&excess), "{excess}");
    let (scale, slope, pivot) = moon_spectrum_factors(0.0, MEAN_DISTANCE_KM);
    assert_eq!((slope, pivot), (REDDENING_SLOPE_PER_NM, REDDENING_PIVOT_NM));
    for l in [360.0, 500.0, 830.0] {
        assert!((scale * (1.0 + slope * (l - pivot)) - r(l)).abs() < 1e-18);
        assert!(r(l) > 0.0);
    }
}

#[test]
fn angular_radius_and_distances() {
    let a = moon::angular_radius_deg(MEAN_DISTANCE_KM);
    assert!((a - 0.259).abs() < 0.001, "{a}");
    // Topocentric distance is the geocentric one less up to an Earth radius, and the
    // angular radius follows it.
    let site = Site::new(51.5, 0.0, 30.0).unwrap();
    let mut t = utc("2026-12-13T00:00:00Z");
    for _ in 0..48 {
        let p = try_moon_position(t, &site, false).unwrap();
        assert!((356_000.0..407_000.0).contains(&p.geocentric_distance_km), "{p:?}");
        let d = p.geocentric_distance_km - p.distance_km;
        assert!((-6380.0..6380.0).contains(&d), "{p:?}");
        // Above the horizon the observer is nearer than the Earth's centre.
        assert!(p.elevation_deg <= 0.5 || d > 0.0, "{p:?}");
        assert!((p.angular_radius_deg - moon::angular_radius_deg(p.distance_km)).abs() < 1e-15);
        assert!((0.0..360.0).contains(&p.azimuth_deg) && (0.0..=1.0).contains(&p.illuminated_fraction));
        t += Duration::minutes(30);
    }
}

#[test]
fn bad_input_names_the_field() {
    let site = Site::new(0.0, 0.0, 0.0).unwrap();
    let e = try_moon_position(Utc.with_ymd_and_hms(3500, 1, 1, 0, 0, 0).unwrap(), &site, false).unwrap_err();
    assert!(e.contains("year 3500"), "{e}");
    let bad = Site {
        latitude_deg: 95.0,
        ..site
    };
    let e = try_moon_position(utc("2026-01-01T00:00:00Z"), &bad, false).unwrap_err();
    assert!(e.starts_with("site.latitude_deg = 95"), "{e}");
    let e = try_moon_geocentric(Utc.with_ymd_and_hms(-20, 1, 1, 0, 0, 0).unwrap()).unwrap_err();
    assert!(e.contains("year -20"), "{e}");
}
