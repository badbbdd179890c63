//! One kinematics for every analysis (MODEL.md §3.1–§3.3, §6): the
//! mechanical generalised coordinates with their inertias and weights, and
//! the linear maps from them to each unit's stroke and each tyre's
//! vertical displacement. The right-hand side, the statics and the
//! linearisation all read the vehicle's geometry from here and nowhere
//! else, so a new vehicle kind (the full vehicle of §6: roll, solid or
//! independent axles) is a new constructor of [`Kinematics`], not a change
//! to every analysis.
//!
//! Strokes are positive in compression: a unit's stroke is the wheel-side
//! point's displacement minus the body point's. A strut force `F` (pushing
//! the body up and the wheel down) has the generalised force `−Sᵀ F`; a
//! tyre force `F_t` (pushing its wheel up) has `+Tᵀ F_t`; gravity has
//! `−m_k g` on every coordinate that carries the mass `m_k` vertically.

/// What a mechanical generalised coordinate is (for labels and modes).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Coordinate {
    /// Body heave z, m (up).
    BodyHeave,
    /// Body pitch θ, rad (nose up).
    BodyPitch,
    /// Heave of the unsprung mass of axle `i` (one side in the half
    /// vehicle; a solid axle's centre in the full one), m.
    AxleHeave(usize),
    /// Body roll φ, rad (positive raises the left side).
    BodyRoll,
    /// Roll of solid axle `i` about its centre, rad.
    AxleRoll(usize),
    /// Heave of the left (`left = true`) or right wheel of independent axle `axle`, m.
    WheelHeave { axle: usize, left: bool },
}

impl Coordinate {
    /// True for a rotation (rad), false for a translation (m).
    pub fn is_rotation(&self) -> bool {
        matches!(
            self,
            Coordinate::BodyPitch | Coordinate::BodyRoll | Coordinate::AxleRoll(_)
        )
    }
}

/// A sparse row: `(coordinate, coefficient)` pairs, in evaluation order.
pub type Row = Vec<(usize, f64)>;

/// The geometry of a vehicle's mechanism.
#[derive(Clone, Debug)]
pub struct Kinematics {
    pub coords: Vec<Coordinate>,
    /// Inertia of each coordinate: kg for a translation, kg m² for a rotation
    /// (the mass matrix is diagonal in these coordinates).
    pub inertia: Vec<f64>,
    /// Mass each coordinate carries vertically (its weight is `−m g`); 0 for rotations.
    pub vertical_mass: Vec<f64>,
    /// Each unit's stroke `δ_u = Σ c q_k`, m.
    pub stroke: Vec<Row>,
    /// Each tyre's wheel-side vertical displacement `w_t = Σ c q_k`, m; the
    /// tyre deflection is `z_r,t − w_t`. Tyre `t` is road input `t`.
    pub tyre: Vec<Row>,
    /// Linear springs `(row, k)` on a coordinate combination `s = row · q`
    /// (anti-roll bars, N m/rad): potential `½ k s²`, generalised force
    /// `−k s rowᵀ`. Zero at the design point.
    pub springs: Vec<(Row, f64)>,
}

/// `Σ c x[k]` over a row, accumulated from zero in the row's order.
#[inline]
pub fn dot(row: &Row, x: &[f64]) -> f64 {
    let mut s = 0.0;
    for &(k, c) in row {
        s += c * x[k];
    }
    s
}

/// `(Σ c q[k], Σ c v[k])` over one row in one pass: a coordinate
/// combination and its rate, each accumulated as [`dot`] does.
#[inline]
pub fn dot2(row: &Row, q: &[f64], v: &[f64]) -> (f64, f64) {
    let (mut s, mut r) = (0.0, 0.0);
    for &(k, c) in row {
        s += c * q[k];
        r += c * v[k];
    }
    (s, r)
}

impl Kinematics {
    /// The paper's half vehicle (one side in the pitch plane, MODEL.md
    /// §3.1–§3.2): coordinates `[z, θ, z_u…]`, unit `u` on axle `a(u)` with
    /// stroke `z_u − z − l θ` (`l = x_G − x`, positive ahead of the CG),
    /// one tyre per axle under its unsprung mass.
    pub fn half_vehicle(
        body_mass: f64,
        pitch_inertia: f64,
        axle_masses: &[f64],
        levers: &[f64],
        unit_axles: &[usize],
    ) -> Kinematics {
        let n = axle_masses.len();
        let mut coords = vec![Coordinate::BodyHeave, Coordinate::BodyPitch];
        coords.extend((0..n).map(Coordinate::AxleHeave));
        let mut inertia = vec![body_mass, pitch_inertia];
        inertia.extend_from_slice(axle_masses);
        let mut vertical_mass = vec![body_mass, 0.0];
        vertical_mass.extend_from_slice(axle_masses);
        let stroke = unit_axles
            .iter()
            .map(|&a| vec![(2 + a, 1.0), (0, -1.0), (1, -levers[a])])
            .collect();
        let tyre = (0..n).map(|a| vec![(2 + a, 1.0)]).collect();
        Kinematics {
            coords,
            inertia,
            vertical_mass,
            stroke,
            tyre,
            springs: Vec::new(),
        }
    }

    /// Both sides of the vehicle (MODEL.md §6): coordinates `[z, θ, φ]`, then
    /// per axle its heave and roll (solid) or its left and right wheel heave
    /// (independent). The body point above a unit at `(x, y)` moves by
    /// `z + l θ + (y − y_G) φ` (roll about the sprung CG, `l = x_G − x`); a
    /// solid axle's point at `y` by `z_a + y φ_a`. Stations are axle-major,
    /// left then right: `unit_station[u] = 2 a + (0 left | 1 right)`, tyre
    /// `t` at station `t`. An anti-roll bar is a torsion spring on
    /// `φ − φ_a` (solid) or on `(δ_L − δ_R) / t_unit` (independent, the
    /// equivalent couple on the two strokes).
    pub fn full_vehicle(
        vehicle: &crate::Vehicle,
        body_mass: f64,
        x_g: f64,
        y_g: f64,
        unit_station: &[usize],
    ) -> Kinematics {
        use crate::vehicle::AxleKind;
        let mut coords = vec![
            Coordinate::BodyHeave,
            Coordinate::BodyPitch,
            Coordinate::BodyRoll,
        ];
        let mut inertia = vec![
            body_mass,
            vehicle.body.pitch_inertia_kg_m2,
            vehicle
                .body
                .roll_inertia_kg_m2
                .expect("validated full layout"),
        ];
        let mut vertical_mass = vec![body_mass, 0.0, 0.0];
        // Per station: the heave coordinate of its wheel side, and the roll
        // coordinate of a solid axle (a point at y moves by heave + y roll).
        let mut wheel_side: Vec<(usize, Option<usize>)> = Vec::new();
        let mut springs = Vec::new();
        let mut arb_independent = Vec::new();
        for (ai, a) in vehicle.axles.iter().enumerate() {
            let k0 = coords.len();
            match a.kind.unwrap_or_default() {
                AxleKind::Solid => {
                    coords.extend([Coordinate::AxleHeave(ai), Coordinate::AxleRoll(ai)]);
                    inertia.extend([a.unsprung_mass_kg, a.roll_inertia_kg_m2.expect("validated")]);
                    vertical_mass.extend([a.unsprung_mass_kg, 0.0]);
                    wheel_side.extend([(k0, Some(k0 + 1)); 2]);
                    if let Some(k) = a.anti_roll_bar_n_m_per_rad.filter(|k| *k > 0.0) {
                        springs.push((vec![(2, 1.0), (k0 + 1, -1.0)], k));
                    }
                }
                AxleKind::Independent => {
                    coords.extend([
                        Coordinate::WheelHeave {
                            axle: ai,
                            left: true,
                        },
                        Coordinate::WheelHeave {
                            axle: ai,
                            left: false,
                        },
                    ]);
                    inertia.extend([a.unsprung_mass_kg; 2]);
                    vertical_mass.extend([a.unsprung_mass_kg; 2]);
                    wheel_side.extend([(k0, None), (k0 + 1, None)]);
                    if let Some(k) = a.anti_roll_bar_n_m_per_rad.filter(|k| *k > 0.0) {
                        arb_independent.push((ai, k));
                    }
                }
            }
        }
        let at = |st: usize, y: f64| -> Row {
            let (heave, roll) = wheel_side[st];
            let mut row = vec![(heave, 1.0)];
            row.extend(roll.map(|r| (r, y)));
            row
        };
        let side_y = |st: usize, track: f64| {
            if st % 2 == 0 {
                0.5 * track
            } else {
                -0.5 * track
            }
        };
        let stroke: Vec<Row> = unit_station
            .iter()
            .map(|&st| {
                let a = &vehicle.axles[st / 2];
                let y = side_y(st, a.unit_track_m.expect("validated"));
                let mut row = at(st, y);
                row.extend([(0, -1.0), (1, -(x_g - a.position_m)), (2, -(y - y_g))]);
                row
            })
            .collect();
        let tyre: Vec<Row> = (0..wheel_side.len())
            .map(|st| {
                at(
                    st,
                    side_y(st, vehicle.axles[st / 2].tyre_track_m.expect("validated")),
                )
            })
            .collect();
        for (ai, k) in arb_independent {
            let t = vehicle.axles[ai].unit_track_m.expect("validated");
            let unit_at = |st: usize| {
                unit_station
                    .iter()
                    .position(|&s| s == st)
                    .expect("one unit per station")
            };
            let mut row: Row = stroke[unit_at(2 * ai)]
                .iter()
                .map(|&(j, c)| (j, c / t))
                .collect();
            row.extend(
                stroke[unit_at(2 * ai + 1)]
                    .iter()
                    .map(|&(j, c)| (j, -c / t)),
            );
            springs.push((row, k));
        }
        Kinematics {
            coords,
            inertia,
            vertical_mass,
            stroke,
            tyre,
            springs,
        }
    }

    /// Adds the springs' generalised forces at coordinates `q` to `gen`.
    #[inline]
    pub fn add_spring_forces(&self, q: &[f64], gen: &mut [f64]) {
        for (row, k) in &self.springs {
            let s = dot(row, q);
            for &(j, c) in row {
                gen[j] -= k * s * c;
            }
        }
    }

    /// Number of mechanical coordinates.
    pub fn len(&self) -> usize {
        self.coords.len()
    }

    pub fn is_empty(&self) -> bool {
        self.coords.is_empty()
    }

    /// The coordinate of axle `a`'s heave, if it has one.
    pub fn axle_heave(&self, a: usize) -> Option<usize> {
        self.coords
            .iter()
            .position(|c| *c == Coordinate::AxleHeave(a))
    }

    /// The generalised force of a vertical force `f` (up) on the body at
    /// lever `l = x_G − x` (ahead of the CG positive).
    pub fn body_point(&self, lever: f64) -> Row {
        let mut row = Vec::new();
        for (k, c) in self.coords.iter().enumerate() {
            match c {
                Coordinate::BodyHeave => row.push((k, 1.0)),
                Coordinate::BodyPitch => row.push((k, lever)),
                _ => {}
            }
        }
        row
    }

    /// Adds the generalised force of strut force `f` of unit `u` to `gen`.
    #[inline]
    pub fn add_strut_force(&self, u: usize, f: f64, gen: &mut [f64]) {
        for &(k, c) in &self.stroke[u] {
            gen[k] -= c * f;
        }
    }

    /// Adds the generalised force of tyre force `f` of tyre `t` to `gen`.
    #[inline]
    pub fn add_tyre_force(&self, t: usize, f: f64, gen: &mut [f64]) {
        for &(k, c) in &self.tyre[t] {
            gen[k] += c * f;
        }
    }

    /// Sets `gen` to the weights `−m_k g`.
    #[inline]
    pub fn set_gravity(&self, gen: &mut [f64]) {
        for (g, m) in gen.iter_mut().zip(&self.vertical_mass) {
            *g = -m * crate::G;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The half vehicle's stroke is `z_u − z − l θ` bit for bit (the form
    /// the model used before this module), and the strut's generalised
    /// force is `(+F, +l F, −F)` on `(z, θ, z_u)` (virtual work: `F δ̇ =
    /// −Q · q̇`, by hand).
    #[test]
    fn half_vehicle_strokes_and_forces_are_the_pitch_plane_ones() {
        let k = Kinematics::half_vehicle(1e4, 3e4, &[350.0, 550.0], &[2.0, -1.8], &[1, 0]);
        let q = [0.013, -0.0071, 0.021, -0.0047];
        for (u, a) in [(0, 1usize), (1, 0)] {
            let by_hand = q[2 + a] - q[0] - [2.0, -1.8][a] * q[1];
            assert_eq!(dot(&k.stroke[u], &q).to_bits(), by_hand.to_bits());
        }
        let mut gen = vec![0.0; 4];
        k.add_strut_force(0, 100.0, &mut gen);
        assert_eq!(gen, vec![100.0, -180.0, 0.0, -100.0]);
        // Virtual work of the strut: F δ̇ + Q·q̇ = 0 for any velocity.
        let v = [0.3, -0.2, 0.5, 0.7];
        let work: f64 =
            gen.iter().zip(&v).map(|(g, x)| g * x).sum::<f64>() + 100.0 * dot(&k.stroke[0], &v);
        assert!(work.abs() < 1e-12);
        assert_eq!(k.body_point(2.0), vec![(0, 1.0), (1, 2.0)]);
    }
}
