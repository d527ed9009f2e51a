//! Colour: CIE XYZ to linear sRGB (D65, IEC 61966-2-1) and the sRGB transfer curve.

/// XYZ → linear sRGB (rows R, G, B), IEC 61966-2-1 as tabulated in `data/` of the design notes.
pub const XYZ_TO_SRGB: [[f64; 3]; 3] = [
    [3.2406, -1.5372, -0.4986],
    [-0.9689, 1.8758, 0.0415],
    [0.0557, -0.2040, 1.0570],
];

/// Linear sRGB (Rec. 709 primaries) from CIE XYZ.
pub fn xyz_to_linear_srgb(xyz: [f64; 3]) -> [f64; 3] {
    XYZ_TO_SRGB.map(|row| row[0] * xyz[0] + row[1] * xyz[1] + row[2] * xyz[2])
}

/// The sRGB encoding curve for a linear value in [0, 1].
pub fn srgb_encode(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d65_white_maps_to_equal_rgb() {
        // D65 white point XYZ = (0.95047, 1, 1.08883).
        let rgb = xyz_to_linear_srgb([0.95047, 1.0, 1.08883]);
        for c in rgb {
            assert!((c - 1.0).abs() < 2e-3, "{rgb:?}");
        }
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-12);
        assert!((srgb_encode(0.001) - 0.01292).abs() < 1e-12);
    }
}
