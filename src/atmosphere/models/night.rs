//! The night sky's own light: the airglow layers and the diffuse background above the
//! atmosphere (integrated starlight and zodiacal light).

use crate::atmosphere::{Constituent, DensityProfile};
use crate::phase::PhaseFunction;

/// The night sky's diffuse light above the atmosphere (`night.background = true`), V mag/arcsec²:
/// 100 S10 (1 S10 = one 10th-magnitude star per square degree = 27.78 V mag/arcsec²) — the
/// zodiacal light at the ecliptic pole, 60 S10 (Leinert et al. 1998, A&AS 127, 1, Table 17:
/// 77 × 10⁻⁸ W m⁻² sr⁻¹ µm⁻¹ at 500 nm, as tabulated in the ESO sky model's
/// `zodiacallight.dat`), plus integrated starlight at high galactic latitude, 40 S10 (Roach &
/// Gordon 1973, Table 2-I: stars fainter than V = 13 give 39.1 S10(V), quoted by Patat 2003,
/// A&A 400, 1183, §9). Both are given the Sun's spectrum.
pub const BACKGROUND_V_MAG_ARCSEC2: f64 = 22.78;

/// The lowest top of the atmosphere (m) that holds every airglow layer (the OI 630 nm layer
/// reaches 320 km).
pub const AIRGLOW_TOP_M: f64 = 320_000.0;

/// The airglow layers of `night.airglow = true`, intensities times `scale`: zenith column
/// intensities (rayleigh) of the ESO Cerro Paranal sky model (Noll et al. 2012, A&A 543, A92;
/// its `airglow_lines.dat` after Hanuschik 2003 and Cosby et al. 2006, scaled to Patat 2008's
/// mean intensities, at a solar radio flux of about 130 sfu), with its emission heights
/// (`airglow_var.dat`). Three tent layers, FWHM 8 km (OH: "a thin layer 8 to 10 km thick",
/// rocket profiles) and 50 km for the F-region's red lines:
///
/// * mesopause, peak 90 km (82–98 km): OH Meinel bands summed over the windows they fill in
///   580–800 nm (30, 67, 66, 139, 437, 1014 R at 590, 622, 652, 690, 735, 780 nm, each as a
///   line as wide as its window), Na D₂/D₁ 27.2/16.0 R (92 km in the model), and the
///   pseudo-continuum, 4.3 R/nm (its value at 543 nm; O₂, NO₂ and FeO at 90 km) with the FeO
///   "orange arc" near 595 nm as a 40 nm wide band of 100 R (the continuum rises to 6.0 R/nm at
///   575–608 nm in the model's template);
/// * OI 557.7 nm, 190 R, peak 97 km (89–105 km);
/// * OI 630.0 / 636.4 nm, 139 / 46 R, peak 270 km (220–320 km).
///
/// The atomic lines are drawn 10 nm wide (a rendering width: hero wavelengths find a 2 nm line
/// five times less often, which showed as green single-pixel fireflies; V magnitudes and
/// luminances barely change).
///
/// O₂ lines in 500–800 nm (73 R in all) and the near-infrared bands beyond 830 nm are left
/// out. Airglow varies with the solar cycle (the green line by 0.5–1.6× between 70 and
/// 200 sfu), the season (Na D by 0.5–1.8×) and through the night: `night.airglow_scale`.
pub fn airglow_constituents(scale: f64) -> Vec<(Constituent, crate::atmosphere::emission::EmissionSection)> {
    use crate::atmosphere::emission::{EmissionLine, EmissionSection};
    let line = |wavelength_nm: f64, rayleigh: f64, width_nm: f64| EmissionLine {
        wavelength_nm,
        rayleigh: rayleigh * scale,
        width_nm,
    };
    let layer = |name: &str, bottom: f64, peak: f64, top: f64| Constituent {
        name: name.into(),
        profile: DensityProfile::Tent {
            bottom_altitude_m: bottom * 1000.0,
            peak_altitude_m: peak * 1000.0,
            top_altitude_m: top * 1000.0,
        },
        scattering: None,
        absorption: None,
        phase: PhaseFunction::Isotropic,
        emission: None,
    };
    vec![
        (
            layer("airglow (OH, Na, continuum)", 82.0, 90.0, 98.0),
            EmissionSection {
                lines: vec![
                    line(590.0, 30.0, 20.0),
                    line(622.0, 67.0, 25.0),
                    line(652.0, 66.0, 25.0),
                    line(690.0, 139.0, 30.0),
                    line(735.0, 437.0, 30.0),
                    line(780.0, 1014.0, 40.0),
                    line(589.0, 27.2, 10.0),
                    line(589.6, 16.0, 10.0),
                    line(595.0, 100.0, 40.0),
                ],
                continuum_rayleigh_per_nm: 4.3 * scale,
                continuum_range_nm: [360.0, 830.0],
            },
        ),
        (
            layer("airglow (OI 557.7 nm)", 89.0, 97.0, 105.0),
            EmissionSection {
                lines: vec![line(557.7, 190.0, 10.0)],
                continuum_rayleigh_per_nm: 0.0,
                continuum_range_nm: [360.0, 830.0],
            },
        ),
        (
            layer("airglow (OI 630.0, 636.4 nm)", 220.0, 270.0, 320.0),
            EmissionSection {
                lines: vec![line(630.0, 139.0, 10.0), line(636.4, 46.0, 10.0)],
                continuum_rayleigh_per_nm: 0.0,
                continuum_range_nm: [360.0, 830.0],
            },
        ),
    ]
}
