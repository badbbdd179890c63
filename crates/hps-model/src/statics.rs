//! Off-design static equilibrium (MODEL.md §3.7, beyond the paper): with the
//! gas charges fixed at the design point, the nonlinear statics for another
//! payload, or a static road step under one axle (a kerb). Connected units
//! equalise their pressures; unconnected ones share unequally (the truck is
//! statically indeterminate). This gives a true static load-sharing
//! coefficient without any time simulation.

use faer::linalg::solvers::Solve;
use faer::Mat;

use crate::kinematics::dot;
use crate::model::Model;
use crate::G;

/// What differs from the design point.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticCase {
    /// Static road height under each axle, m (a kerb: one non-zero entry).
    pub road_heights_m: Vec<f64>,
    /// Extra sprung payload, kg (may be negative, not below −sprung mass).
    pub extra_mass_kg: f64,
    /// Where the extra payload sits, m behind the front axle.
    pub extra_mass_position_m: f64,
}

impl StaticCase {
    /// The design point itself (no road step, no payload).
    pub fn design(model: &Model) -> Self {
        StaticCase {
            road_heights_m: vec![0.0; model.axles.len()],
            extra_mass_kg: 0.0,
            extra_mass_position_m: model.x_g,
        }
    }

    /// A kerb of `height_m` under axle `axle`.
    pub fn kerb(model: &Model, axle: usize, height_m: f64) -> Self {
        let mut c = Self::design(model);
        c.road_heights_m[axle] = height_m;
        c
    }
}

/// The solved static state.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticSolution {
    /// Coordinates `[z, θ, z_u…, V_c…]` from the design equilibrium (SI).
    pub coordinates: Vec<f64>,
    /// Tyre force per axle, N.
    pub tyre_force: Vec<f64>,
    /// Strut force per unit, N.
    pub strut_force: Vec<f64>,
    /// Gauge P1 per unit, Pa.
    pub p1: Vec<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Largest residual at the solution: forces relative to the weight,
    /// pressure differences relative to the static pressure.
    pub residual: f64,
}

impl StaticSolution {
    /// Static load-sharing coefficient `n F_i / Σ F_k` of each axle of a group
    /// (axle indices), from the tyre forces.
    pub fn lsc(&self, group: &[usize]) -> Vec<f64> {
        let sum: f64 = group.iter().map(|&i| self.tyre_force[i]).sum();
        group
            .iter()
            .map(|&i| group.len() as f64 * self.tyre_force[i] / sum)
            .collect()
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StaticError {
    #[error("{field} = {value}: expected {expected}")]
    Input {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("no static equilibrium found after {iterations} Newton iterations (residual {residual:.3e}); a tyre may have lifted off or a gas volume run out")]
    NoConvergence { iterations: usize, residual: f64 },
}

struct Residual {
    r: Vec<f64>,
    tyre: Vec<f64>,
    strut: Vec<f64>,
    p1: Vec<f64>,
}

/// Scaled static residual at coordinates `q`; `None` outside the gas domain.
fn residual(model: &Model, case: &StaticCase, q: &[f64]) -> Option<Residual> {
    let lay = &model.layout;
    let kin = &model.kinematics;
    let nm = lay.n_mech();
    let mut p1 = vec![0.0; model.units.len()];
    let mut strut = vec![0.0; model.units.len()];
    for (ui, up) in model.units.iter().enumerate() {
        let mut dv = up.area * dot(&kin.stroke[ui], q);
        for c in 0..model.conductors.len() {
            dv -= model.incidence(ui, c) * q[lay.volume(c)];
        }
        // At rest: no valve flow, so P1 balances the gas and the piston weight.
        p1[ui] = up.still_side_pressure(up.gas.pressure(dv)?);
        strut[ui] = up.area * p1[ui];
    }
    let tyre: Vec<f64> = model
        .axles
        .iter()
        .enumerate()
        .map(|(ai, a)| {
            (a.k_t * (case.road_heights_m[ai] - dot(&kin.tyre[ai], q)) + a.f_t0).max(0.0)
        })
        .collect();
    let mut r = vec![0.0; lay.n_coords()];
    kin.set_gravity(&mut r[..nm]);
    // The payload's weight at its position on the body.
    for (k, c) in kin.body_point(model.x_g - case.extra_mass_position_m) {
        r[k] -= c * case.extra_mass_kg * G;
    }
    for (t, f) in tyre.iter().enumerate() {
        kin.add_tyre_force(t, *f, &mut r);
    }
    for (u, f) in strut.iter().enumerate() {
        kin.add_strut_force(u, *f, &mut r);
    }
    kin.add_spring_forces(q, &mut r);
    // Forces relative to the weight, moments to the weight times 5 m.
    let wscale = model.body_mass * G;
    for (k, c) in kin.coords.iter().enumerate() {
        r[k] /= if c.is_rotation() {
            wscale * 5.0
        } else {
            wscale
        };
    }
    for (c, cd) in model.conductors.iter().enumerate() {
        r[lay.volume(c)] = (p1[cd.from] - p1[cd.to]) / model.units[cd.from].p10;
    }
    Some(Residual { r, tyre, strut, p1 })
}

fn norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

/// Solves the nonlinear statics by damped Newton with a central-difference
/// Jacobian (the residual is smooth away from tyre lift-off).
pub fn solve_statics(model: &Model, case: &StaticCase) -> Result<StaticSolution, StaticError> {
    if case.road_heights_m.len() != model.axles.len() {
        return Err(StaticError::Input {
            field: "road_heights_m",
            value: case.road_heights_m.len() as f64,
            expected: "one road height (m) per axle",
        });
    }
    if let Some(h) = case.road_heights_m.iter().find(|h| !h.is_finite()) {
        return Err(StaticError::Input {
            field: "road_heights_m",
            value: *h,
            expected: "finite heights in m",
        });
    }
    if !(case.extra_mass_kg.is_finite() && case.extra_mass_kg > -model.body_mass) {
        return Err(StaticError::Input {
            field: "extra_mass_kg",
            value: case.extra_mass_kg,
            expected: "a finite payload in kg above minus the sprung mass",
        });
    }
    if !case.extra_mass_position_m.is_finite() {
        return Err(StaticError::Input {
            field: "extra_mass_position_m",
            value: case.extra_mass_position_m,
            expected: "a finite position in m",
        });
    }
    let n = model.layout.n_coords();
    let scale: Vec<f64> = (0..n)
        .map(|j| {
            if j >= model.layout.n_mech() {
                model.units[0].area
            } else {
                1.0
            }
        })
        .collect();
    let mut q = vec![0.0; n];
    let mut res = residual(model, case, &q).expect("design point is inside the gas domain");
    for it in 0..60 {
        let r0 = norm(&res.r);
        if r0 <= 1e-12 {
            return Ok(StaticSolution {
                coordinates: q,
                tyre_force: res.tyre,
                strut_force: res.strut,
                p1: res.p1,
                iterations: it,
                residual: r0,
            });
        }
        let mut jac = Mat::<f64>::zeros(n, n);
        for j in 0..n {
            let h = 1e-7 * scale[j];
            let mut qp = q.clone();
            qp[j] += h;
            let mut qm = q.clone();
            qm[j] -= h;
            let (Some(rp), Some(rm)) = (residual(model, case, &qp), residual(model, case, &qm))
            else {
                return Err(StaticError::NoConvergence {
                    iterations: it,
                    residual: r0,
                });
            };
            for i in 0..n {
                jac[(i, j)] = (rp.r[i] - rm.r[i]) / (2.0 * h);
            }
        }
        let rhs = Mat::<f64>::from_fn(n, 1, |i, _| -res.r[i]);
        let step = jac.partial_piv_lu().solve(&rhs);
        let mut t = 1.0;
        let mut next = None;
        for _ in 0..40 {
            let trial: Vec<f64> = (0..n).map(|i| q[i] + t * step[(i, 0)]).collect();
            if let Some(rt) = residual(model, case, &trial) {
                if norm(&rt.r) < r0 {
                    next = Some((trial, rt));
                    break;
                }
            }
            t *= 0.5;
        }
        let Some((qn, rn)) = next else {
            return Err(StaticError::NoConvergence {
                iterations: it,
                residual: r0,
            });
        };
        q = qn;
        res = rn;
    }
    Err(StaticError::NoConvergence {
        iterations: 60,
        residual: norm(&res.r),
    })
}
