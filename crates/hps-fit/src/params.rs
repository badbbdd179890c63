//! Free parameters: fields of the vehicle file named by a path, with
//! bounds and a scaling.
//!
//! A path is `key(.key)*`, each key optionally followed by selectors:
//! `[3]` (an index), `[*]` (every element) or `[M]` (the element whose
//! `name` is `M`). `units[*].valve.area_m2` is one value shared by every
//! unit; `axles[M].unsprung_mass_kg` the intermediate axle's mass.
//!
//! A specification is `PATH` (bounds: half and twice the current value,
//! within the field's validity), `PATH=LO,HI` (the value itself, in the
//! field's SI unit) or `PATH*=LO,HI` (a common factor on every matched
//! value, which keeps their ratios: `units[*].gas_volume_m3*=0.5,2`).
//! Bounds must lie within the field's plausibility range
//! ([`hps_model::LIMITS`]). A parameter with positive bounds is fitted in
//! `ln p`, any other linearly in `(p − lo) / (hi − lo)`.

use serde::Serialize;
use serde_json::Value;

use crate::FitError;

/// One selector after a key.
#[derive(Clone, Debug, PartialEq)]
enum Selector {
    Index(usize),
    All,
    Named(String),
}

#[derive(Clone, Debug, PartialEq)]
struct Segment {
    key: String,
    selectors: Vec<Selector>,
}

/// How the fitted number maps to the file's values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// Every matched field takes the value.
    Value,
    /// Every matched field is its base value times the factor.
    Factor,
}

/// The fitted variable's scaling.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// `u = ln p`.
    Log,
    /// `u = (p − lo) / (hi − lo)`.
    Linear,
}

/// A free parameter resolved against a vehicle file.
#[derive(Clone, Debug, Serialize)]
pub struct FreeParameter {
    /// The specification's path, e.g. `units[*].valve.area_m2`.
    pub path: String,
    pub kind: Kind,
    pub lo: f64,
    pub hi: f64,
    pub scale: Scale,
    /// The start value (the base file's value, the mean where the matched
    /// fields differ; 1 for a factor).
    pub start: f64,
    /// The unit of the value (empty for a factor or a dimensionless field).
    pub unit: String,
    /// The concrete fields, e.g. `units[0].valve.area_m2`, with their base values.
    pub fields: Vec<(String, f64)>,
    /// Remarks made while resolving (differing start values, a clamped start).
    pub notes: Vec<String>,
    #[serde(skip)]
    locations: Vec<Vec<Step>>,
}

#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

fn parse_path(path: &str) -> Result<Vec<Segment>, String> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!(
                "`{part}` is not a key (letters, digits and `_`, then optional [i], [*] or [NAME])"
            ));
        }
        let mut selectors = Vec::new();
        while !rest.is_empty() {
            let Some(end) = rest.find(']').filter(|_| rest.starts_with('[')) else {
                return Err(format!("`{part}`: unbalanced brackets"));
            };
            let inner = &rest[1..end];
            selectors.push(if inner == "*" {
                Selector::All
            } else if let Ok(i) = inner.parse::<usize>() {
                Selector::Index(i)
            } else if !inner.is_empty() {
                Selector::Named(inner.to_string())
            } else {
                return Err(format!("`{part}`: empty brackets"));
            });
            rest = &rest[end + 1..];
        }
        out.push(Segment {
            key: key.to_string(),
            selectors,
        });
    }
    Ok(out)
}

fn display(steps: &[Step]) -> String {
    let mut s = String::new();
    for st in steps {
        match st {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Every numeric location `path` names in `root`.
fn resolve(root: &Value, path: &[Segment]) -> Result<Vec<Vec<Step>>, String> {
    let mut frontier: Vec<(Vec<Step>, &Value)> = vec![(Vec::new(), root)];
    for seg in path {
        let mut next = Vec::new();
        for (steps, v) in frontier {
            let Some(child) = v.get(&seg.key) else {
                let keys: Vec<&str> = v
                    .as_object()
                    .map(|o| o.keys().map(String::as_str).collect())
                    .unwrap_or_default();
                return Err(format!(
                    "`{}` has no field `{}` (it has: {})",
                    if steps.is_empty() {
                        "the file".to_string()
                    } else {
                        display(&steps)
                    },
                    seg.key,
                    if keys.is_empty() {
                        "none".to_string()
                    } else {
                        keys.join(", ")
                    }
                ));
            };
            let mut here = steps.clone();
            here.push(Step::Key(seg.key.clone()));
            let mut level = vec![(here, child)];
            for sel in &seg.selectors {
                let mut deeper = Vec::new();
                for (st, val) in level {
                    let Some(arr) = val.as_array() else {
                        return Err(format!("`{}` is not a list", display(&st)));
                    };
                    let mut push = |i: usize| {
                        let mut s = st.clone();
                        s.push(Step::Index(i));
                        deeper.push((s, &arr[i]));
                    };
                    match sel {
                        Selector::All => (0..arr.len()).for_each(&mut push),
                        Selector::Index(i) if *i < arr.len() => push(*i),
                        Selector::Index(i) => {
                            return Err(format!(
                                "`{}` has {} entries, no index {i}",
                                display(&st),
                                arr.len()
                            ))
                        }
                        Selector::Named(n) => {
                            let Some(i) = arr
                                .iter()
                                .position(|e| e.get("name").and_then(Value::as_str) == Some(n))
                            else {
                                let names: Vec<&str> = arr
                                    .iter()
                                    .filter_map(|e| e.get("name").and_then(Value::as_str))
                                    .collect();
                                return Err(format!(
                                    "`{}` has no entry named `{n}` (names: {})",
                                    display(&st),
                                    names.join(", ")
                                ));
                            };
                            push(i)
                        }
                    }
                }
                level = deeper;
            }
            next.extend(level);
        }
        frontier = next;
    }
    if frontier.is_empty() {
        return Err("matches no field (an empty list)".into());
    }
    for (st, v) in &frontier {
        if !v.is_number() {
            return Err(format!("`{}` is not a number ({v})", display(st)));
        }
    }
    Ok(frontier.into_iter().map(|(s, _)| s).collect())
}

/// The plausibility range of a concrete field, from [`hps_model::LIMITS`]
/// (the element index of the top-level list written `[]`).
pub fn limit_of(field: &str) -> Option<hps_model::Limit> {
    let generic = match (field.find('['), field.find(']')) {
        (Some(a), Some(b)) if a < b && field[..a].chars().all(|c| c != '.') => {
            format!("{}[]{}", &field[..a], &field[b + 1..])
        }
        _ => field.to_string(),
    };
    let trimmed = generic
        .rsplit_once('[')
        .filter(|(_, tail)| tail.ends_with(']') && tail[..tail.len() - 1].parse::<usize>().is_ok())
        .map(|(head, _)| head.to_string());
    hps_model::LIMITS
        .iter()
        .find(|l| l.field == generic || Some(l.field) == trimmed.as_deref())
        .copied()
}

fn number_pair(s: &str) -> Option<(f64, f64)> {
    let (a, b) = s.split_once(',')?;
    Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
}

impl FreeParameter {
    /// Parses `spec` and resolves it against the vehicle file `root`.
    ///
    /// # Errors
    /// [`FitError::Parameter`] naming the specification: a path that names
    /// no numeric field, bounds that are not `lo < hi` or lie outside a
    /// field's validity, a factor or log bound that is not positive.
    pub fn resolve(spec: &str, root: &Value) -> Result<FreeParameter, FitError> {
        let err = |message: String| FitError::Parameter {
            spec: spec.to_string(),
            message,
        };
        let (path, kind, bounds) = if let Some((p, b)) = spec.split_once("*=") {
            (p, Kind::Factor, Some(b))
        } else if let Some((p, b)) = spec.split_once('=') {
            (p, Kind::Value, Some(b))
        } else {
            (spec, Kind::Value, None)
        };
        let path = path.trim();
        let segments = parse_path(path).map_err(err)?;
        let locations = resolve(root, &segments).map_err(err)?;
        let fields: Vec<(String, f64)> = locations
            .iter()
            .map(|l| {
                let v = get(root, l).and_then(Value::as_f64).unwrap_or(f64::NAN);
                (display(l), v)
            })
            .collect();
        let limits: Vec<Option<hps_model::Limit>> =
            fields.iter().map(|(f, _)| limit_of(f)).collect();
        let unit = match kind {
            Kind::Factor => String::new(),
            Kind::Value => limits
                .iter()
                .flatten()
                .next()
                .map_or("", |l| l.unit)
                .to_string(),
        };
        let mut notes = Vec::new();
        let mean = fields.iter().map(|f| f.1).sum::<f64>() / fields.len() as f64;
        let (lo, hi) = match bounds {
            Some(b) => number_pair(b).ok_or_else(|| {
                err(format!(
                    "bounds `{b}`: expected LO,HI (two numbers{})",
                    if kind == Kind::Factor {
                        ", factors"
                    } else {
                        ", in the field's SI unit"
                    }
                ))
            })?,
            None if mean > 0.0 => {
                let (mut lo, mut hi) = (mean / 2.0, mean * 2.0);
                for l in limits.iter().flatten() {
                    lo = lo.max(l.lo);
                    hi = hi.min(l.hi);
                }
                notes.push(format!("bounds not given: {lo:e} to {hi:e} (half and twice the start value, within the field's validity)"));
                (lo, hi)
            }
            None => {
                return Err(err(format!(
                    "the current value is {mean}: give bounds as {path}=LO,HI"
                )))
            }
        };
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(err(format!(
                "bounds {lo}, {hi}: expected LO < HI, both finite"
            )));
        }
        if kind == Kind::Factor && lo <= 0.0 {
            return Err(err(format!(
                "factor bounds {lo}, {hi}: expected positive factors"
            )));
        }
        for ((field, base), limit) in fields.iter().zip(&limits) {
            let Some(l) = limit else { continue };
            let (a, b) = match kind {
                Kind::Value => (lo, hi),
                Kind::Factor => (base * lo, base * hi),
            };
            if a < l.lo || b > l.hi {
                return Err(err(format!(
                    "bounds give {field} from {a:e} to {b:e}, outside its validity: expected values from {}",
                    l.describe()
                )));
            }
        }
        let mut start = match kind {
            Kind::Value => mean,
            Kind::Factor => 1.0,
        };
        if kind == Kind::Value && fields.iter().any(|f| f.1 != mean) {
            notes.push(format!(
                "the matched fields differ ({}); they all start at their mean {mean:e} (use `*=` to fit a common factor instead)",
                fields.iter().map(|f| format!("{} = {:e}", f.0, f.1)).collect::<Vec<_>>().join(", ")
            ));
        }
        if !(lo..=hi).contains(&start) {
            let c = start.clamp(lo, hi);
            notes.push(format!(
                "the start value {start:e} lies outside the bounds; the fit starts at {c:e}"
            ));
            start = c;
        }
        Ok(FreeParameter {
            path: path.to_string(),
            kind,
            lo,
            hi,
            scale: if lo > 0.0 { Scale::Log } else { Scale::Linear },
            start,
            unit,
            fields,
            notes,
            locations,
        })
    }

    /// The scaled variable of value `p`.
    pub fn to_scaled(&self, p: f64) -> f64 {
        match self.scale {
            Scale::Log => p.ln(),
            Scale::Linear => (p - self.lo) / (self.hi - self.lo),
        }
    }

    /// The value of scaled variable `u`.
    /// The bounds' own scaled values give the bounds exactly (`exp(ln hi)`
    /// may differ from `hi` in the last bit).
    pub fn from_scaled(&self, u: f64) -> f64 {
        if u == self.to_scaled(self.lo) {
            return self.lo;
        }
        if u == self.to_scaled(self.hi) {
            return self.hi;
        }
        match self.scale {
            Scale::Log => u.exp(),
            Scale::Linear => self.lo + u * (self.hi - self.lo),
        }
    }

    /// `dp/du` at `u`: turns a scaled standard error into one of the value.
    pub fn derivative(&self, u: f64) -> f64 {
        match self.scale {
            Scale::Log => u.exp(),
            Scale::Linear => self.hi - self.lo,
        }
    }

    /// Writes value `p` into `root` (a copy of the base file).
    pub fn apply(&self, root: &mut Value, p: f64) {
        for (loc, (_, base)) in self.locations.iter().zip(&self.fields) {
            let v = match self.kind {
                Kind::Value => p,
                Kind::Factor => base * p,
            };
            if let Some(slot) = get_mut(root, loc) {
                *slot = serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number);
            }
        }
    }
}

fn get<'a>(root: &'a Value, steps: &[Step]) -> Option<&'a Value> {
    steps.iter().try_fold(root, |v, s| match s {
        Step::Key(k) => v.get(k),
        Step::Index(i) => v.get(*i),
    })
}

fn get_mut<'a>(root: &'a mut Value, steps: &[Step]) -> Option<&'a mut Value> {
    steps.iter().try_fold(root, |v, s| match s {
        Step::Key(k) => v.get_mut(k),
        Step::Index(i) => v.get_mut(*i),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file() -> Value {
        serde_json::json!({
            "units": [
                {"name": "F", "gas_volume_m3": 1e-3, "valve": {"area_m2": 6e-5}},
                {"name": "M", "gas_volume_m3": 2e-3, "valve": {"area_m2": 6e-5}}
            ],
            "oil": {"viscosity_pa_s": 0.08}
        })
    }

    /// Wildcards, names and indices select the fields written by hand.
    #[test]
    fn paths_select_the_named_fields() {
        let f = file();
        let p = FreeParameter::resolve("units[*].valve.area_m2=1e-5,8e-5", &f).unwrap();
        assert_eq!(
            p.fields.iter().map(|x| x.0.as_str()).collect::<Vec<_>>(),
            ["units[0].valve.area_m2", "units[1].valve.area_m2"]
        );
        assert_eq!(p.unit, "m^2");
        let q = FreeParameter::resolve("units[M].gas_volume_m3", &f).unwrap();
        assert_eq!(q.fields, vec![("units[1].gas_volume_m3".to_string(), 2e-3)]);
        assert_eq!((q.lo, q.hi), (1e-3, 4e-3));
        // A factor keeps the ratio 1 : 2 of the two gas volumes.
        let r = FreeParameter::resolve("units[*].gas_volume_m3*=0.5,2", &f).unwrap();
        let mut g = f.clone();
        r.apply(&mut g, 1.5);
        assert_eq!(g["units"][0]["gas_volume_m3"], 1.5e-3);
        assert_eq!(g["units"][1]["gas_volume_m3"], 3e-3);
        // Log scaling round-trips.
        assert!((r.from_scaled(r.to_scaled(1.7)) - 1.7).abs() < 1e-15);
    }

    /// A path naming no field, and bounds outside the field's validity
    /// (LIMITS: oil viscosity 1e-4 to 10 Pa s), are errors naming them.
    #[test]
    fn bad_paths_and_bounds_are_named() {
        let f = file();
        let e = FreeParameter::resolve("units[*].valve.are_m2", &f)
            .unwrap_err()
            .to_string();
        assert!(e.contains("are_m2") && e.contains("area_m2"), "{e}");
        let e = FreeParameter::resolve("units[R].gas_volume_m3", &f)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`R`") && e.contains("F, M"), "{e}");
        let e = FreeParameter::resolve("oil.viscosity_pa_s=0,20", &f)
            .unwrap_err()
            .to_string();
        assert!(e.contains("validity") && e.contains("Pa s"), "{e}");
        let e = FreeParameter::resolve("oil.viscosity_pa_s=0.1,0.01", &f)
            .unwrap_err()
            .to_string();
        assert!(e.contains("LO < HI"), "{e}");
        let e = FreeParameter::resolve("oil=1,2", &f)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a number"), "{e}");
    }

    #[test]
    fn limits_are_found_for_indexed_fields() {
        assert_eq!(limit_of("units[3].valve.area_m2").unwrap().unit, "m^2");
        assert_eq!(limit_of("units[0].stroke_limits_m[1]").unwrap().lo, 1e-3);
        assert_eq!(limit_of("oil.viscosity_pa_s").unwrap().hi, 10.0);
        assert_eq!(
            limit_of("reference_road.band_cycles_per_m[1]")
                .unwrap()
                .unit,
            "cycles/m"
        );
    }
}
