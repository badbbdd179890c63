//! Typed values of the flags that are more than one number: design lists,
//! speed lists, wavenumber bands, diameter bounds and valve
//! linearisations. Each is a `FromStr` type that clap's value parser calls
//! once, while it reads the command line, so the command modules receive
//! values and never parse strings (ripgrep's low-level arguments). A bad
//! value is clap's usage error (exit code 2): clap names the flag and the
//! value, the message here says what is wrong and the unit expected. The
//! Python front end parses its options with [`parse_flag`], which words
//! the error as clap does.

use std::fmt;
use std::str::FromStr;

use anyhow::{Context, Result};
use hps_linear::ValveLinearisation;
use hps_model::Model;
use hps_road::Band;
use hps_study::Design;

use crate::design::lim;

/// Parses the value `s` of flag `flag` as `T`, with clap's wording
/// (`invalid value 'S' for 'FLAG': why`): the Python front end's options
/// are the CLI's flag values.
pub fn parse_flag<T>(flag: &str, s: &str) -> Result<T>
where
    T: FromStr,
    T::Err: fmt::Display,
{
    s.parse::<T>()
        .map_err(|e| anyhow::anyhow!("invalid value '{s}' for '{flag}': {e}"))
}

/// `t` parsed as a number in `range`; the message names the token and the
/// range with its unit.
fn ranged_number(range: lim::Range<f64>, t: &str) -> Result<f64, String> {
    crate::design::ranged(range)(t).map_err(|e| format!("`{t}`: {e}"))
}

/// A `--designs` list: `unconnected` and/or conductor diameters in mm,
/// comma separated, in the order given. Not empty, at most
/// [`lim::MAX_LIST`], each design once: two designs are the same when
/// [`Design::same`] says so (their diameters agree to a relative 1e-9 or
/// round to the same µm), since equal designs would overwrite each other's
/// rows and files.
#[derive(Clone, Debug, PartialEq)]
pub struct Designs(pub Vec<Design>);

impl FromStr for Designs {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let mut out: Vec<(&str, Design)> = Vec::new();
        let entries: Vec<&str> = s.split(',').map(str::trim).collect();
        if entries.iter().any(|t| t.is_empty()) && entries.iter().any(|t| !t.is_empty()) {
            return Err(format!(
                "`{s}` has an empty entry: expected `unconnected` and/or conductor diameters in mm, comma separated"
            ));
        }
        for t in entries.into_iter().filter(|t| !t.is_empty()) {
            let d = if t.eq_ignore_ascii_case("unconnected") {
                Design::Unconnected
            } else if t.parse::<f64>().is_ok() {
                // Divided (not multiplied by 1e-3) so that `30` is exactly
                // the paper's 0.030 m.
                Design::ConductorDiameter(ranged_number(lim::DIAMETER_MM, t)? / 1e3)
            } else {
                return Err(format!(
                    "`{t}` is neither `unconnected` nor a conductor diameter in mm"
                ));
            };
            if let Some((first, e)) = out.iter().find(|(_, e)| e.same(&d)) {
                return Err(format!(
                    "`{t}` repeats `{first}` (both are {}); expected each design once",
                    e.label()
                ));
            }
            out.push((t, d));
        }
        if out.len() > lim::MAX_LIST {
            return Err(format!(
                "{} designs; expected at most {}",
                out.len(),
                lim::MAX_LIST
            ));
        }
        if out.is_empty() {
            return Err("the list is empty: expected `unconnected` and/or conductor diameters in mm, comma separated".into());
        }
        Ok(Designs(out.into_iter().map(|(_, d)| d).collect()))
    }
}

/// A `--speeds-kmh` list: speeds in km/h within [`lim::ROAD_SPEED_KMH`],
/// comma separated, at most [`lim::MAX_LIST`]. Values in km/h, as given.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedsKmh(pub Vec<f64>);

impl FromStr for SpeedsKmh {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let v = s
            .split(',')
            .map(|t| t.trim().parse::<f64>().ok())
            .collect::<Option<Vec<f64>>>()
            .filter(|v| !v.is_empty())
            .ok_or_else(|| "expected speeds in km/h, comma separated".to_string())?;
        if v.len() > lim::MAX_LIST {
            return Err(format!(
                "{} speeds; expected at most {}",
                v.len(),
                lim::MAX_LIST
            ));
        }
        for t in s.split(',') {
            ranged_number(lim::ROAD_SPEED_KMH, t.trim())?;
        }
        for (k, x) in v.iter().enumerate() {
            if v[..k].contains(x) {
                return Err(format!("{x} km/h is given twice; expected each speed once"));
            }
        }
        Ok(SpeedsKmh(v))
    }
}

/// A road wavenumber band `NMIN,NMAX` in cycles/m (`--band`,
/// `--band-cycles-per-m`): each end within [`lim::BAND_CYCLES_PER_M`],
/// `NMIN < NMAX`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandArg(pub Band);

impl FromStr for BandArg {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let nums: Vec<f64> = parts.iter().filter_map(|p| p.parse::<f64>().ok()).collect();
        if parts.len() != 2 || nums.len() != 2 {
            return Err("expected two numbers n_min,n_max in cycles/m".into());
        }
        for p in &parts {
            ranged_number(lim::BAND_CYCLES_PER_M, p)?;
        }
        Band::new(nums[0], nums[1])
            .map(BandArg)
            .map_err(|e| e.to_string())
    }
}

/// `--bounds-mm LO,HI`: the conductor diameter's search interval, mm, each
/// end within [`lim::DIAMETER_MM`], `0 < LO < HI`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundsMm(pub [f64; 2]);

impl FromStr for BoundsMm {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let v: Vec<f64> = s
            .split(',')
            .filter_map(|t| t.trim().parse::<f64>().ok())
            .collect();
        if v.len() != 2
            || s.split(',').count() != 2
            || !(v[0].is_finite() && v[1].is_finite() && v[0] > 0.0 && v[0] < v[1])
        {
            return Err("expected lo,hi with 0 < lo < hi, in mm".into());
        }
        for t in s.split(',') {
            ranged_number(lim::DIAMETER_MM, t.trim())?;
        }
        Ok(BoundsMm([v[0], v[1]]))
    }
}

/// A `--valve` linearisation, as typed: resolved against a model by
/// [`ValveArg::resolve`] (the stochastic one needs the model's spectral
/// solution).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum ValveArg {
    /// Gaussian equivalent at the vehicle's reference road (MODEL.md §3.4).
    #[default]
    Stochastic,
    /// The tangent at the static point.
    Tangent,
    /// Harmonic equivalent at this stroke velocity amplitude, m/s.
    Harmonic { stroke_velocity_m_per_s: f64 },
    /// Harmonic equivalent at this valve flow amplitude, m³/s.
    HarmonicFlow { flow_m3_per_s: f64 },
}

impl FromStr for ValveArg {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let amplitude =
            |t: &str, what: &str, (lo, hi, unit): lim::Range<f64>| match t.parse::<f64>() {
                Ok(v) if v.is_finite() && lo <= v && v <= hi => Ok(v),
                Ok(v) => Err(format!(
                    "{what} = {v}: expected a number from {lo} to {hi} {unit}"
                )),
                _ => Err(format!("{what}: `{t}` is not an amplitude in {unit}")),
            };
        match s {
            "stochastic" => Ok(ValveArg::Stochastic),
            "tangent" => Ok(ValveArg::Tangent),
            _ => {
                if let Some(v) = s.strip_prefix("harmonic:") {
                    Ok(ValveArg::Harmonic {
                        stroke_velocity_m_per_s: amplitude(
                            v,
                            "harmonic",
                            lim::HARMONIC_VELOCITY_M_PER_S,
                        )?,
                    })
                } else if let Some(q) = s.strip_prefix("harmonic-flow:") {
                    Ok(ValveArg::HarmonicFlow {
                        flow_m3_per_s: amplitude(q, "harmonic-flow", lim::HARMONIC_FLOW_M3_PER_S)?,
                    })
                } else {
                    Err("expected `stochastic`, `tangent`, `harmonic:<m/s>` or `harmonic-flow:<m^3/s>`".into())
                }
            }
        }
    }
}

impl fmt::Display for ValveArg {
    /// The flag's value (parses back to the same `ValveArg`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ValveArg::Stochastic => write!(f, "stochastic"),
            ValveArg::Tangent => write!(f, "tangent"),
            ValveArg::Harmonic {
                stroke_velocity_m_per_s: v,
            } => write!(f, "harmonic:{v}"),
            ValveArg::HarmonicFlow { flow_m3_per_s: q } => write!(f, "harmonic-flow:{q}"),
        }
    }
}

/// A resolved `--valve`: the linearisation and the line that reports print for it.
pub struct ValveSpec {
    pub valve: ValveLinearisation,
    pub description: String,
}

impl ValveArg {
    /// The linearisation for `model`; `stochastic` solves the fixed point at
    /// the vehicle's reference road (MODEL.md §3.4).
    pub fn resolve(&self, model: &Model) -> Result<ValveSpec> {
        let plain = |valve: ValveLinearisation| ValveSpec {
            description: valve.describe(),
            valve,
        };
        match *self {
            ValveArg::Tangent => Ok(plain(ValveLinearisation::Tangent)),
            ValveArg::Harmonic {
                stroke_velocity_m_per_s,
            } => Ok(plain(ValveLinearisation::harmonic_stroke_velocity(
                model,
                stroke_velocity_m_per_s,
            ))),
            ValveArg::HarmonicFlow { flow_m3_per_s } => {
                Ok(plain(ValveLinearisation::Harmonic(vec![
                    flow_m3_per_s;
                    model.units.len()
                ])))
            }
            ValveArg::Stochastic => {
                let st = hps_study::reference_stochastic_linearisation(model)
                    .context("--valve stochastic")?;
                let r = &st.road;
                let description = format!(
                    "stochastic at ISO 8608 class {}, {}-{} cycles/m, {:.0} km/h ({} fixed-point iterations): {}",
                    r.class, r.band_cycles_per_m[0], r.band_cycles_per_m[1], r.speed_kmh, st.iterations, st.valve_description
                );
                Ok(ValveSpec {
                    valve: st.valve,
                    description,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // References: the flag grammar of the README ("Input limits") and the
    // paper's designs (d = 10, 20, 30 mm as exact literals).
    #[test]
    fn designs_parse_to_the_papers_exact_values() {
        let d: Designs = "10, 20,30,unconnected".parse().unwrap();
        assert_eq!(d.0, Design::paper().to_vec());
    }

    #[test]
    fn designs_refuse_repeats_by_value_and_by_resolution() {
        let e = "10,10.0".parse::<Designs>().unwrap_err();
        assert!(e.contains("`10.0` repeats `10`"), "{e}");
        // 20 and 20.0000001 mm differ by 1e-10 m, below the labels' 1 µm.
        let e = "20,20.0000001".parse::<Designs>().unwrap_err();
        assert!(e.contains("repeats `20`"), "{e}");
        assert!("20,20.001".parse::<Designs>().is_ok());
        assert!(" , ".parse::<Designs>().unwrap_err().contains("is empty"));
        // Found by a hostile-input sweep: an empty entry was dropped silently.
        let e = "10,,20".parse::<Designs>().unwrap_err();
        assert!(e.contains("has an empty entry"), "{e}");
        let e = "60,60.0".parse::<SpeedsKmh>().unwrap_err();
        assert!(e.contains("60 km/h is given twice"), "{e}");
        assert_eq!("60,70".parse::<SpeedsKmh>().unwrap().0, [60.0, 70.0]);
    }

    #[test]
    fn valve_values_round_trip_through_display() {
        for s in [
            "stochastic",
            "tangent",
            "harmonic:0.25",
            "harmonic-flow:0.001",
        ] {
            let v: ValveArg = s.parse().unwrap();
            assert_eq!(v.to_string(), s);
        }
        let e = "harmonic:99".parse::<ValveArg>().unwrap_err();
        assert_eq!(e, "harmonic = 99: expected a number from 0 to 10 m/s");
    }

    #[test]
    fn bands_and_bounds_check_order_and_range() {
        let b: BandArg = "0.01,0.5".parse().unwrap();
        assert_eq!((b.0.n_min(), b.0.n_max()), (0.01, 0.5));
        assert!("0.5,0.01".parse::<BandArg>().is_err());
        assert!("0.01,1e9"
            .parse::<BandArg>()
            .unwrap_err()
            .contains("cycles/m"));
        assert_eq!("5,40".parse::<BoundsMm>().unwrap().0, [5.0, 40.0]);
        assert!("40,5".parse::<BoundsMm>().is_err());
        assert!("5,1e6".parse::<BoundsMm>().unwrap_err().contains("mm"));
    }
}

/// A `--coherence` of the two wheel tracks (MODEL.md §6), as typed:
/// `isotropic` (Robson's, with the vehicle's track spacing), `one`
/// (identical tracks) or the path of a `wavenumber_cycles_per_m,coherence`
/// CSV table. Resolved against the vehicle by [`CoherenceArg::resolve`].
#[derive(Clone, Debug, PartialEq)]
pub enum CoherenceArg {
    Isotropic,
    One,
    Table(std::path::PathBuf),
}

impl FromStr for CoherenceArg {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "isotropic" => Ok(CoherenceArg::Isotropic),
            "one" => Ok(CoherenceArg::One),
            "" => Err(
                "expected `isotropic`, `one` or the path of a wavenumber_cycles_per_m,coherence CSV"
                    .into(),
            ),
            path => Ok(CoherenceArg::Table(path.into())),
        }
    }
}

impl CoherenceArg {
    /// The coherence for `vehicle`; `None` when no flag was given (the
    /// vehicle's default, [`hps_study::default_coherence`]).
    ///
    /// # Errors
    /// A coherence other than `one` for a half vehicle (it runs on one
    /// track), a table that cannot be read or that is not a coherence in
    /// [0, 1] (naming the file, the row and the value).
    pub fn resolve(
        arg: Option<&CoherenceArg>,
        vehicle: &hps_model::Vehicle,
    ) -> Result<Option<hps_road::Coherence>> {
        let Some(arg) = arg else {
            return Ok(None);
        };
        let Some(track_m) = vehicle.road_track_spacing_m() else {
            if *arg != CoherenceArg::One {
                return Err(crate::design::usage(format!(
                    "--coherence: vehicle {:?} is a half vehicle (one side on one track); a coherence of two tracks needs \"layout\": \"full\"",
                    vehicle.name
                )));
            }
            return Ok(Some(hps_road::Coherence::One));
        };
        Ok(Some(match arg {
            CoherenceArg::Isotropic => hps_road::Coherence::Isotropic { track_m },
            CoherenceArg::One => hps_road::Coherence::One,
            CoherenceArg::Table(path) => {
                let text = std::fs::read_to_string(path).with_context(|| {
                    format!(
                        "--coherence: cannot read the table {} (expected `isotropic`, `one` or the path of a \
                         wavenumber_cycles_per_m,coherence CSV)",
                        path.display()
                    )
                })?;
                hps_road::Coherence::from_csv(&text)
                    .with_context(|| format!("--coherence: invalid table {}", path.display()))?
            }
        }))
    }
}
