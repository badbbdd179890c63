//! Modal analysis (like MATLAB's `damp`): eigenvalues of A, natural frequency,
//! damping ratio, and a label from the dominant motion of the eigenvector.
//!
//! The label weighs each coordinate of the mode shape by its energy,
//! `K_kk |φ_k|² + M_kk |λ φ_k|²` from the second-order network, so that
//! heave (m), pitch (rad) and oil volume (m³) compare on one scale.

use faer::c64;
use hps_model::{Coordinate, Model};

use crate::{LinearError, Linearisation};

/// What moves most in a mode.
#[derive(Clone, Debug, PartialEq)]
pub enum ModeKind {
    BodyBounce,
    Pitch,
    /// One axle's unsprung mass (wheel hop), by axle name.
    Hop(String),
    /// The axles of a group hopping together, by group name.
    GroupInPhase(String),
    /// The axles of a group hopping against each other, by group name.
    GroupAntiPhase(String),
    /// Oil moving through a conductor (a real, first-order mode), by name.
    Conductor(String),
    /// Body roll (full vehicle).
    Roll,
    /// One solid axle rolling (axle tramp), by axle name.
    Tramp(String),
    /// Two solid axles rolling against each other (warp).
    Warp,
}

impl ModeKind {
    pub fn label(&self) -> String {
        match self {
            ModeKind::BodyBounce => "body bounce".into(),
            ModeKind::Pitch => "pitch".into(),
            ModeKind::Hop(a) => format!("hop {a}"),
            ModeKind::GroupInPhase(g) => format!("{g} in-phase hop"),
            ModeKind::GroupAntiPhase(g) => format!("{g} anti-phase hop"),
            ModeKind::Conductor(c) => format!("conductor {c}"),
            ModeKind::Roll => "roll".into(),
            ModeKind::Tramp(a) => format!("tramp {a}"),
            ModeKind::Warp => "warp".into(),
        }
    }
}

/// One mode (a conjugate pair counts once).
#[derive(Clone, Debug)]
pub struct Mode {
    /// Eigenvalue λ, rad/s (the one with Im λ ≥ 0).
    pub eigenvalue: c64,
    /// Undamped natural frequency |λ| / 2π, Hz.
    pub natural_hz: f64,
    /// Damped frequency |Im λ| / 2π, Hz (0 for a real mode).
    pub damped_hz: f64,
    /// Damping ratio −Re λ / |λ|.
    pub damping_ratio: f64,
    pub kind: ModeKind,
    /// Energy share of each coordinate (name, fraction), largest first.
    pub shares: Vec<(String, f64)>,
}

/// All modes of the linear model, sorted by natural frequency.
pub fn modes(model: &Model, lin: &Linearisation) -> Result<Vec<Mode>, LinearError> {
    let a = lin.state_space.a();
    let evd = a
        .eigen()
        .map_err(|_| LinearError::Singular("eigendecomposition failed"))?;
    let vals = evd.S().column_vector();
    let vecs = evd.U();
    let so = &lin.second_order;
    let lay = &model.layout;
    let nq = lay.n_coords();
    let names: Vec<String> = lin.state_space.states()[..nq]
        .iter()
        .map(|s| s.name.trim_end_matches('\'').to_string())
        .collect();
    let mut out = Vec::new();
    for k in 0..vals.nrows() {
        let lam = vals[k];
        if lam.im < 0.0 {
            continue;
        }
        let mut e: Vec<f64> = (0..nq)
            .map(|i| {
                let phi = vecs[(i, k)];
                so.stiffness[(i, i)] * phi.norm_sqr() + so.mass[(i, i)] * (lam * phi).norm_sqr()
            })
            .collect();
        let total: f64 = e.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        e.iter_mut().for_each(|v| *v /= total);
        let kind = classify(model, &e, |i| vecs[(i, k)]);
        let mut shares: Vec<(String, f64)> = names.iter().cloned().zip(e.iter().copied()).collect();
        shares.sort_by(|x, y| y.1.total_cmp(&x.1));
        let wn = lam.norm();
        out.push(Mode {
            eigenvalue: lam,
            natural_hz: wn / (2.0 * std::f64::consts::PI),
            damped_hz: lam.im.abs() / (2.0 * std::f64::consts::PI),
            damping_ratio: if wn > 0.0 { -lam.re / wn } else { 1.0 },
            kind,
            shares,
        });
    }
    out.sort_by(|x, y| x.natural_hz.total_cmp(&y.natural_hz));
    Ok(out)
}

fn classify(model: &Model, share: &[f64], phi: impl Fn(usize) -> c64) -> ModeKind {
    let lay = &model.layout;
    let k = (0..share.len())
        .max_by(|&i, &j| share[i].total_cmp(&share[j]))
        .unwrap_or(0);
    if k >= lay.n_mech() {
        // Every line carrying at least half the dominant one's energy (two
        // symmetric lines share a mode equally): "ML-RR + MR-RL".
        let n = lay.n_mech();
        let mut lines: Vec<usize> = (0..model.conductors.len())
            .filter(|&c| share.get(n + c).is_some_and(|&e| e >= 0.5 * share[k]))
            .collect();
        if lines.is_empty() {
            lines.push(k - n);
        }
        let names: Vec<&str> = lines
            .iter()
            .map(|&c| model.conductors[c].name.as_str())
            .collect();
        // Two lines: their volumes in or against the direction each file
        // gives (`from` → `to`).
        let phase = match lines[..] {
            [a, b] if (phi(n + a) * phi(n + b).conj()).re >= 0.0 => " in phase",
            [_, _] => " anti-phase",
            _ => "",
        };
        return ModeKind::Conductor(format!("{}{phase}", names.join(" + ")));
    }
    let kin = &model.kinematics;
    let axle = match kin.coords[k] {
        Coordinate::BodyHeave => return ModeKind::BodyBounce,
        Coordinate::BodyPitch => return ModeKind::Pitch,
        Coordinate::BodyRoll => return ModeKind::Roll,
        Coordinate::AxleRoll(a) => {
            // Another axle rolling against it with a comparable share: warp.
            let partner = (0..kin.len())
                .filter(|&i| i != k && matches!(kin.coords[i], Coordinate::AxleRoll(_)))
                .max_by(|&i, &j| share[i].total_cmp(&share[j]));
            if let Some(p) = partner {
                if share[p] >= 0.25 * share[k] && (phi(k) * phi(p).conj()).re < 0.0 {
                    return ModeKind::Warp;
                }
            }
            return ModeKind::Tramp(model.vehicle.axles[a].name.clone());
        }
        Coordinate::WheelHeave { axle, left } => {
            let side = if left { 'L' } else { 'R' };
            return ModeKind::Hop(format!("{}{side}", model.vehicle.axles[axle].name));
        }
        Coordinate::AxleHeave(a) => a,
    };
    let name = &model.vehicle.axles[axle].name;
    for g in &model.vehicle.groups {
        if !g.axles.contains(name) {
            continue;
        }
        // The strongest partner in the group decides between a group mode and a single hop.
        let partner = g
            .axles
            .iter()
            .filter(|b| *b != name)
            .filter_map(|b| model.vehicle.axle_index(b))
            .filter_map(|b| model.kinematics.axle_heave(b))
            .max_by(|&i, &j| share[i].total_cmp(&share[j]));
        if let Some(p) = partner {
            if share[p] >= 0.25 * share[k] {
                let corr = (phi(k) * phi(p).conj()).re;
                return if corr >= 0.0 {
                    ModeKind::GroupInPhase(g.name.clone())
                } else {
                    ModeKind::GroupAntiPhase(g.name.clone())
                };
            }
        }
    }
    ModeKind::Hop(name.clone())
}
