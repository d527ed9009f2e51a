//! Names of the enum-valued settings, derived from the enums themselves: [`named_enum!`]
//! gives an enum its list of variants (`ALL`), each variant's TOML / CLI name, a parser
//! whose error lists every allowed name, and `Display`. The names are the ones serde uses for
//! the TOML (`rename_all = "kebab-case"`); a test checks they agree.

/// Implements `ALL`, `name`, `parse`, `allowed` and `Display` for a fieldless enum.
#[macro_export]
macro_rules! named_enum {
    ($ty:ty, $what:literal, [$($variant:ident => $name:literal),+ $(,)?]) => {
        impl $ty {
            /// Every variant, in documentation order.
            pub const ALL: [$ty; [$($name),+].len()] = [$(<$ty>::$variant),+];

            /// The name used in the TOML and on the command line.
            pub fn name(self) -> &'static str {
                match self {
                    $(<$ty>::$variant => $name),+
                }
            }

            /// The allowed names, quoted and comma-separated.
            pub fn allowed() -> String {
                Self::ALL.iter().map(|k| format!("\"{}\"", k.name())).collect::<Vec<_>>().join(", ")
            }

            /// Parses a name; the error lists the allowed ones.
            pub fn parse(name: &str) -> Result<Self, String> {
                Self::ALL
                    .into_iter()
                    .find(|k| k.name() == name)
                    .ok_or_else(|| format!("unknown {} {name:?}: allowed are {}", $what, Self::allowed()))
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

/// A value as written in a message: numbers too large or too small to read in positional
/// notation (f64's `Display` writes `1e308` with 309 digits) in scientific notation, anything
/// else as it is.
pub fn shown(value: impl std::fmt::Display) -> String {
    let s = value.to_string();
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x != 0.0 && (x.abs() >= 1e10 || x.abs() < 1e-6) => format!("{x:e}"),
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use crate::distance::DistanceSamplerKind;
    use crate::integrator::{HeroMis, IntegratorKind};
    use serde::Serialize;

    /// The name serde writes for a unit variant.
    fn serde_name<T: Serialize>(v: T) -> String {
        #[derive(Serialize)]
        struct W<T> {
            v: T,
        }
        let s = toml::to_string(&W { v }).unwrap();
        s.trim().trim_start_matches("v = ").trim_matches('"').to_string()
    }

    #[test]
    fn names_agree_with_the_toml_and_parse_back() {
        for k in DistanceSamplerKind::ALL {
            assert_eq!(serde_name(k), k.name());
            assert_eq!(DistanceSamplerKind::parse(k.name()), Ok(k));
        }
        for k in IntegratorKind::ALL {
            assert_eq!(serde_name(k), k.name());
            assert_eq!(IntegratorKind::parse(k.name()), Ok(k));
        }
        for k in HeroMis::ALL {
            assert_eq!(serde_name(k), k.name());
        }
        for k in crate::integrator::MsEstimator::ALL {
            assert_eq!(serde_name(k), k.name());
            assert_eq!(crate::integrator::MsEstimator::parse(k.name()), Ok(k));
        }
        let e = DistanceSamplerKind::parse("magic").unwrap_err();
        assert_eq!(
            e,
            "unknown sampler \"magic\": allowed are \"free-flight\", \"nds\", \"shadow-aware\", \"shadow-aware-product\""
        );
        assert_eq!(DistanceSamplerKind::ALL.len(), 4);
    }
}
