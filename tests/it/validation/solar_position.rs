//! `dusk::astro` against published values: the SPA paper's test case, Meeus's worked example,
//! USNO almanac tables, JPL-ephemeris event times and Bennett's refraction formula.
//!
//! Sources, each quoted where it is used:
//! * Reda & Andreas, "Solar Position Algorithm for Solar Radiation Applications", NREL/TP-560-34302
//!   (2004/2008), Table A5.1 (the test case of its appendix A.5);
//! * Meeus, *Astronomical Algorithms*, 2nd ed. (1998), Example 25.b;
//! * U.S. Naval Observatory, Astronomical Applications Dept., "Rise and Set for the Sun" and
//!   "Civil Twilight" one-year tables (Universal Time), as shipped in the solar-positioning
//!   crate's tests/data/usno/raw/ (minute resolution);
//! * the solar-positioning crate's tests/data/jpl_events.csv: Skyfield 1.55 with JPL DE440s,
//!   apparent unrefracted topocentric solar centre on WGS84 at sea level, TT−UT1 = 69.184 s;
//! * Bennett, "The calculation of astronomical refraction in marine navigation", J. Navigation
//!   35 (1982) 255, as given by Meeus eq. (16.4).

use chrono::{DateTime, Duration, NaiveDate, Utc};
use dusk::astro::{Site, TwilightTimes, evening_span, evening_twilight, parse_utc, sun_position};
use solar_positioning::time::JulianDate;
use solar_positioning::{Location, RefractionCorrection, SolarPositions};

fn utc(s: &str) -> DateTime<Utc> {
    parse_utc(s).unwrap()
}

fn date(s: &str) -> NaiveDate {
    dusk::astro::parse_date(s).unwrap()
}

fn minutes_between(a: DateTime<Utc>, b: DateTime<Utc>) -> f64 {
    (a - b).num_milliseconds() as f64 / 60_000.0
}

/// NREL SPA report, Table A5.1: 2003-10-17 12:30:30 local time (zone −7 h), latitude
/// 39.742476°, longitude −105.1786°, elevation 1830.14 m, 820 hPa, 11 °C, ΔT = 67 s →
/// topocentric zenith angle 50.11162°, azimuth (from north) 194.34024°; the same table gives
/// the unrefracted topocentric elevation e0 = 39.872046° and the geocentric α = 202.22741°,
/// δ = −9.31434°.
#[test]
fn spa_paper_test_case() {
    let t = DateTime::parse_from_rfc3339("2003-10-17T12:30:30-07:00").unwrap();
    let location = Location {
        latitude: 39.742476,
        longitude: -105.1786,
    };
    let p = SolarPositions::new()
        .at(
            &t,
            location,
            1830.14,
            67.0,
            Some(RefractionCorrection::new(820.0, 11.0).unwrap()),
        )
        .unwrap();
    assert!(
        (p.zenith_angle() - 50.11162).abs() < 0.001,
        "zenith {}",
        p.zenith_angle()
    );
    assert!((p.azimuth() - 194.34024).abs() < 0.001, "azimuth {}", p.azimuth());

    // The wrapper (ΔT from the estimator, no refraction) gives the paper's unrefracted e0: a
    // wrong sign of the longitude, a lost zone offset, an azimuth from the south or a
    // geocentric position (parallax 0.0024°) would not.
    let site = Site::new(39.742476, -105.1786, 1830.14).unwrap();
    let s = sun_position(t.with_timezone(&Utc), &site, false);
    assert!((s.elevation_deg - 39.872046).abs() < 0.001, "e0 {}", s.elevation_deg);
    assert!((s.azimuth_deg - 194.34024).abs() < 0.001, "azimuth {}", s.azimuth_deg);
    assert_eq!(s.refraction_deg, 0.0);
}

/// Meeus, Example 25.b (the Sun by VSOP87, 1992 October 13.0 TD = JDE 2448908.5): apparent
/// right ascension 198.378178°, apparent declination −7.783871°.
#[test]
fn meeus_example_25b_apparent_right_ascension_and_declination() {
    // JD 2448908.5 with ΔT = 0: the ephemeris day is the TD instant of the example.
    let jd = JulianDate::new(2448908.5, 0.0).unwrap();
    let p = SolarPositions::new().for_time_from_julian(jd).unwrap();
    assert!(
        (p.right_ascension() - 198.378178).abs() < 0.001,
        "α {}",
        p.right_ascension()
    );
    assert!((p.declination() - (-7.783871)).abs() < 0.001, "δ {}", p.declination());
}

/// (place, latitude, longitude, local date of the evening, USNO's time (UTC), which event).
struct Usno {
    place: &'static str,
    lat: f64,
    lon: f64,
    evening_of: &'static str,
    expected: Option<&'static str>,
    civil: bool,
}

/// USNO Astronomical Applications Dept., one-year tables in Universal Time. An evening's
/// event can fall on the next UT date (west longitudes): the row is the UT date of the event.
/// `None`: the table marks the Sun continuously below (`----`, `====`) or above (`****`,
/// `////`) that elevation on that date.
const USNO: &[Usno] = &[
    // Singapore SG, E103 50, N01 17. "Rise and Set" 2020, Mar 20: set 11:15 UT.
    Usno {
        place: "Singapore",
        lat: 1.0 + 17.0 / 60.0,
        lon: 103.0 + 50.0 / 60.0,
        evening_of: "2020-03-20",
        expected: Some("2020-03-20T11:15:00Z"),
        civil: false,
    },
    // Singapore, "Civil Twilight" 2023, Mar 20: end 11:36 UT.
    Usno {
        place: "Singapore",
        lat: 1.0 + 17.0 / 60.0,
        lon: 103.0 + 50.0 / 60.0,
        evening_of: "2023-03-20",
        expected: Some("2023-03-20T11:36:00Z"),
        civil: true,
    },
    // Auckland NZ, E174 48, S36 50. "Rise and Set" 2020, Jun 21: set 05:12 UT.
    Usno {
        place: "Auckland",
        lat: -(36.0 + 50.0 / 60.0),
        lon: 174.0 + 48.0 / 60.0,
        evening_of: "2020-06-21",
        expected: Some("2020-06-21T05:12:00Z"),
        civil: false,
    },
    // Auckland, "Civil Twilight" 2023, Jun 21: end 05:40 UT.
    Usno {
        place: "Auckland",
        lat: -(36.0 + 50.0 / 60.0),
        lon: 174.0 + 48.0 / 60.0,
        evening_of: "2023-06-21",
        expected: Some("2023-06-21T05:40:00Z"),
        civil: true,
    },
    // Brasilia BR, W047 51, S15 48. "Rise and Set" 2020, Sep 1: set 21:06 UT.
    Usno {
        place: "Brasilia",
        lat: -(15.0 + 48.0 / 60.0),
        lon: -(47.0 + 51.0 / 60.0),
        evening_of: "2020-09-01",
        expected: Some("2020-09-01T21:06:00Z"),
        civil: false,
    },
    // Brasilia, "Civil Twilight" 2023, Sep 1: end 21:27 UT.
    Usno {
        place: "Brasilia",
        lat: -(15.0 + 48.0 / 60.0),
        lon: -(47.0 + 51.0 / 60.0),
        evening_of: "2023-09-01",
        expected: Some("2023-09-01T21:27:00Z"),
        civil: true,
    },
    // Anchorage US, W149 52, N61 13. "Rise and Set" 2020, row Dec 22: set 00:42 UT (the
    // evening of Dec 21, local time).
    Usno {
        place: "Anchorage",
        lat: 61.0 + 13.0 / 60.0,
        lon: -(149.0 + 52.0 / 60.0),
        evening_of: "2020-12-21",
        expected: Some("2020-12-22T00:42:00Z"),
        civil: false,
    },
    // Anchorage, "Civil Twilight" 2020, row Dec 22: end 01:44 UT.
    Usno {
        place: "Anchorage",
        lat: 61.0 + 13.0 / 60.0,
        lon: -(149.0 + 52.0 / 60.0),
        evening_of: "2020-12-21",
        expected: Some("2020-12-22T01:44:00Z"),
        civil: true,
    },
    // Longyearbyen NO, E015 38, N78 13. "Rise and Set" 2020, Feb 20: set 13:15 UT (the Sun
    // back for 4 h a day).
    Usno {
        place: "Longyearbyen",
        lat: 78.0 + 13.0 / 60.0,
        lon: 15.0 + 38.0 / 60.0,
        evening_of: "2020-02-20",
        expected: Some("2020-02-20T13:15:00Z"),
        civil: false,
    },
    // Longyearbyen, E015 39, N78 13, "Civil Twilight" 2023, Nov 1: end 13:41 UT (high-latitude
    // winter, the Sun below the horizon all day).
    Usno {
        place: "Longyearbyen",
        lat: 78.0 + 13.0 / 60.0,
        lon: 15.0 + 39.0 / 60.0,
        evening_of: "2023-11-01",
        expected: Some("2023-11-01T13:41:00Z"),
        civil: true,
    },
    // Longyearbyen, 2020 Dec 21: "----" (the Sun below the horizon all day), 2023 Dec 21
    // civil "====" (below −6° all day), 2020 Jun 21 "****" (above the horizon all day).
    Usno {
        place: "Longyearbyen",
        lat: 78.0 + 13.0 / 60.0,
        lon: 15.0 + 38.0 / 60.0,
        evening_of: "2020-12-21",
        expected: None,
        civil: false,
    },
    Usno {
        place: "Longyearbyen",
        lat: 78.0 + 13.0 / 60.0,
        lon: 15.0 + 39.0 / 60.0,
        evening_of: "2023-12-21",
        expected: None,
        civil: true,
    },
    Usno {
        place: "Longyearbyen",
        lat: 78.0 + 13.0 / 60.0,
        lon: 15.0 + 38.0 / 60.0,
        evening_of: "2020-06-21",
        expected: None,
        civil: false,
    },
    // McMurdo Station AQ, E166 40, S77 51. "Rise and Set" 2020, Apr 15: set 03:42 UT;
    // "Civil Twilight" 2023, May 1: end 03:43 UT (austral autumn, the Sun up ~5 h).
    Usno {
        place: "McMurdo",
        lat: -(77.0 + 51.0 / 60.0),
        lon: 166.0 + 40.0 / 60.0,
        evening_of: "2020-04-15",
        expected: Some("2020-04-15T03:42:00Z"),
        civil: false,
    },
    Usno {
        place: "McMurdo",
        lat: -(77.0 + 51.0 / 60.0),
        lon: 166.0 + 40.0 / 60.0,
        evening_of: "2023-05-01",
        expected: Some("2023-05-01T03:43:00Z"),
        civil: true,
    },
];

/// Sunset and the end of civil twilight within a minute of the USNO tables (which round to
/// the minute), the polar days and nights included.
#[test]
fn sunset_and_civil_end_match_usno_tables() {
    let mut wrong = Vec::new();
    for u in USNO {
        let site = Site::new(u.lat, u.lon, 0.0).unwrap();
        let tw = evening_twilight(date(u.evening_of), &site);
        let got = if u.civil { tw.civil_end } else { tw.sunset };
        let what = if u.civil { "civil end" } else { "sunset" };
        match (got, u.expected.map(utc)) {
            (Some(g), Some(e)) if minutes_between(g, e).abs() <= 1.0 => {}
            (None, None) => {}
            (g, e) => wrong.push(format!("{} {} {what}: got {g:?}, USNO {e:?}", u.place, u.evening_of)),
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}

/// Nautical and astronomical ends (and civil ones) against the crate's JPL fixture
/// (tests/data/jpl_events.csv: Skyfield 1.55, DE440s), within a minute. The fixture's rows
/// are UT days; the evening of a west-longitude date ends on the next UT day.
#[test]
fn twilight_ends_match_jpl_de440s_events() {
    type Row = (&'static str, f64, f64, &'static str, [Option<&'static str>; 3]);
    let rows: [Row; 7] = [
        // Longyearbyen, 2020-02-16 (the Sun 2 h above −0.83° a day).
        (
            "Longyearbyen",
            78.216667,
            15.633333,
            "2020-02-16",
            [
                Some("2020-02-16T15:04:04.891Z"),
                Some("2020-02-16T17:09:54.784Z"),
                Some("2020-02-16T19:12:06.130Z"),
            ],
        ),
        // The equator at 179.9° E, 2020-06-10.
        (
            "equator 179.9E",
            0.0,
            179.9,
            "2020-06-10",
            [
                Some("2020-06-10T06:25:59.239Z"),
                Some("2020-06-10T06:52:08.116Z"),
                Some("2020-06-10T07:18:23.769Z"),
            ],
        ),
        // Golden CO (the SPA site), evening of 2003-10-16 local = UT day 2003-10-17.
        (
            "Golden",
            39.742476,
            -105.1786,
            "2003-10-16",
            [
                Some("2003-10-17T00:47:29.515Z"),
                Some("2003-10-17T01:18:46.303Z"),
                Some("2003-10-17T01:49:57.946Z"),
            ],
        ),
        // Vienna, the March equinox 2024.
        (
            "Vienna",
            48.21,
            16.37,
            "2024-03-20",
            [
                Some("2024-03-20T17:38:55.654Z"),
                Some("2024-03-20T18:15:37.840Z"),
                Some("2024-03-20T18:53:33.088Z"),
            ],
        ),
        // Auckland, the December solstice 2024.
        (
            "Auckland",
            -36.84,
            174.74,
            "2024-12-21",
            [
                Some("2024-12-21T08:10:38.112Z"),
                Some("2024-12-21T08:49:00.840Z"),
                Some("2024-12-21T09:32:07.120Z"),
            ],
        ),
        // Anchorage, evening of 2020-07-04: civil twilight ends, nautical never does (the
        // fixture's UT day 2020-07-05 has no −12° or −18° set).
        (
            "Anchorage",
            61.21666666666667,
            -149.86666666666667,
            "2020-07-04",
            [Some("2020-07-05T09:47:30.443Z"), None, None],
        ),
        // Longyearbyen 2020-04-16: the Sun stays above −6° (no set at any of the three).
        ("Longyearbyen", 78.216667, 15.633333, "2020-04-16", [None, None, None]),
    ];
    let mut wrong = Vec::new();
    for (place, lat, lon, day, want) in rows {
        let tw = evening_twilight(date(day), &Site::new(lat, lon, 0.0).unwrap());
        let got = [tw.civil_end, tw.nautical_end, tw.astronomical_end];
        for (i, name) in ["civil", "nautical", "astronomical"].iter().enumerate() {
            match (got[i], want[i].map(utc)) {
                (Some(g), Some(e)) if minutes_between(g, e).abs() <= 1.0 => {}
                (None, None) => {}
                (g, e) => wrong.push(format!("{place} {day} {name} end: got {g:?}, JPL {e:?}")),
            }
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}

/// Bennett's formula (Meeus eq. 16.4): refraction R = cot(h + 7.31/(h + 4.4)) arcminutes at
/// apparent altitude h, for 1010 hPa and 10 °C, accurate to 0.07′ against Garfinkel's tables;
/// scaled by (P/1010)(283/(273 + T)) (Meeus, below eq. 16.4) to dusk's 1013.25 hPa, 15 °C.
fn bennett_arcmin(apparent_deg: f64) -> f64 {
    let h = apparent_deg;
    let r = 1.0 / (h + 7.31 / (h + 4.4)).to_radians().tan();
    r * (1013.25 / 1010.0) * (283.0 / 288.0)
}

/// The refraction `sun_position` adds agrees with Bennett's formula at the apparent horizon
/// (34.0′ at 15 °C, 34.5′ at 10 °C) to 0.2′ and at 10° (5.3′) and 45° (0.98′) to 0.1′ (Meeus:
/// Sæmundsson's formula, the crate's, is consistent with Bennett's to about 0.1′; at the
/// horizon the two differ by 0.14′), and stops below SPA's cut-off.
#[test]
fn refraction_matches_bennett() {
    let site = Site::new(30.0, 16.37, 0.0).unwrap();
    // The Sun (60° at noon) sets over the afternoon of 2024-03-20: find when its apparent centre is at `h`.
    let (noon, late) = (utc("2024-03-20T11:00:00Z"), utc("2024-03-20T17:45:00Z"));
    let at_apparent = |h: f64| {
        let (mut a, mut b) = (noon, late);
        for _ in 0..60 {
            let m = a + (b - a) / 2;
            if sun_position(m, &site, true).elevation_deg > h {
                a = m;
            } else {
                b = m;
            }
        }
        sun_position(a, &site, true)
    };
    for (h, tolerance_arcmin) in [(0.0, 0.2), (10.0, 0.1), (45.0, 0.1)] {
        let p = at_apparent(h);
        let r = p.refraction_deg * 60.0;
        let want = bennett_arcmin(p.elevation_deg);
        assert!(
            (r - want).abs() < tolerance_arcmin,
            "apparent {:.4}°: refraction {r:.3}′, Bennett {want:.3}′",
            p.elevation_deg
        );
    }
    // The published horizon value itself: 34.5′ at 10 °C, 1010 hPa (×0.98580 → 34.0′).
    let horizon = at_apparent(0.0).refraction_deg * 60.0;
    assert!((horizon - 34.5 * 0.98580).abs() < 0.2, "{horizon}′");
    // Below the cut-off (geometric −0.83337°) nothing is added.
    let night = sun_position(utc("2024-03-20T19:00:00Z"), &site, true);
    assert!(night.elevation_deg < -5.0 && night.refraction_deg == 0.0, "{night:?}");
    // Off: the geometric elevation.
    let t = utc("2024-03-20T16:00:00Z");
    assert_eq!(sun_position(t, &site, false).refraction_deg, 0.0);
}

/// The sweep window brackets the evening: 30 min before sunset to 30 min after the
/// astronomical end where both happen (Vienna, against the JPL times above), and local noon to
/// the lowest Sun where neither does (Longyearbyen at midsummer: the Sun lowest near local
/// midnight, 00:00 − 1h02m local mean time offset = 22:57 UTC).
#[test]
fn evening_span_brackets_the_twilight() {
    let vienna = Site::new(48.21, 16.37, 0.0).unwrap();
    let (a, b) = evening_span(date("2024-03-20"), &vienna).unwrap();
    let tw: TwilightTimes = evening_twilight(date("2024-03-20"), &vienna);
    assert_eq!(a, tw.sunset.unwrap() - Duration::minutes(30));
    assert!(minutes_between(b, utc("2024-03-20T18:53:33.088Z") + Duration::minutes(30)).abs() <= 1.0);

    let svalbard = Site::new(78.216667, 15.633333, 0.0).unwrap();
    let (a, b) = evening_span(date("2020-06-21"), &svalbard).unwrap();
    assert_eq!(a, dusk::astro::local_noon(date("2020-06-21"), &svalbard));
    // Lower culmination: the transit (12:00 − 1h02.5m + equation of time ≈ +1.8 min) + 12 h.
    let lower = utc("2020-06-21T22:59:00Z");
    assert!(minutes_between(b, lower).abs() <= 3.0, "{b}");
}

/// Positions at 0.01°: at the instants JPL DE440s (Skyfield, the same fixture) puts the Sun's
/// unrefracted centre at −6°, −12° and −18°, SPA's geometric elevation is that angle. Fifteen
/// published-ephemeris positions at five places and dates; the Sun sinks 0.1–0.25° a minute
/// there, so the fixture's millisecond times fix the elevation far below 0.01°.
#[test]
fn elevations_at_jpl_twilight_instants_match_to_a_hundredth_of_a_degree() {
    let rows: [(f64, f64, [&str; 3]); 5] = [
        (
            78.216667,
            15.633333,
            [
                "2020-02-16T15:04:04.891Z",
                "2020-02-16T17:09:54.784Z",
                "2020-02-16T19:12:06.130Z",
            ],
        ),
        (
            0.0,
            179.9,
            [
                "2020-06-10T06:25:59.239Z",
                "2020-06-10T06:52:08.116Z",
                "2020-06-10T07:18:23.769Z",
            ],
        ),
        (
            39.742476,
            -105.1786,
            [
                "2003-10-17T00:47:29.515Z",
                "2003-10-17T01:18:46.303Z",
                "2003-10-17T01:49:57.946Z",
            ],
        ),
        (
            48.21,
            16.37,
            [
                "2024-03-20T17:38:55.654Z",
                "2024-03-20T18:15:37.840Z",
                "2024-03-20T18:53:33.088Z",
            ],
        ),
        (
            -36.84,
            174.74,
            [
                "2024-12-21T08:10:38.112Z",
                "2024-12-21T08:49:00.840Z",
                "2024-12-21T09:32:07.120Z",
            ],
        ),
    ];
    for (lat, lon, times) in rows {
        let site = dusk::astro::Site::new(lat, lon, 0.0).unwrap();
        for (t, want) in times.iter().zip([-6.0, -12.0, -18.0]) {
            let p = dusk::astro::sun_position(dusk::astro::parse_utc(t).unwrap(), &site, false);
            assert!(
                (p.elevation_deg - want).abs() < 0.01,
                "({lat}, {lon}) at {t}: {} vs {want}",
                p.elevation_deg
            );
        }
    }
}
