//! The road input under each axle at time t: delayed positions, road heights and road velocities, and their breakpoint times.

use crate::error::RoadError;
use crate::speed::Speed;
use crate::RoadProfile;

/// Road height (m) and road velocity `dz_r/dt` (m/s) under one axle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RoadInput {
    /// Road height `z_r` (m).
    pub height: f64,
    /// Road velocity `dz_r/dt = V dz/dx` (m/s).
    pub velocity: f64,
}

/// A road travelled at constant speed by a vehicle with axles at fixed
/// distances behind the front axle.
///
/// The front axle is at road position `x_front(t) = x_front0 + V t` (m); axle j,
/// `x_j` metres behind it, at `x_front(t) − x_j`, so it sees the front axle's
/// input exactly `x_j / V` later (exact wheelbase delay).
///
/// "Axle" here is a road input: a wheel station of a full vehicle (MODEL.md
/// §6), which runs on one of the road's tracks ([`AxleInputs::with_tracks`]).
#[derive(Debug, Clone)]
pub struct AxleInputs<R> {
    /// One profile per track.
    roads: Vec<R>,
    /// The track each axle runs on.
    track: Vec<usize>,
    speed: Speed,
    axles: Vec<f64>,
    front_start: f64,
}

impl<R: RoadProfile> AxleInputs<R> {
    /// `axle_positions_m`: distance of each axle behind the front axle (m,
    /// finite, ≥ 0; the front axle itself is 0), in the model's axle order.
    /// `front_start_m`: road position of the front axle at `t = 0` (m, finite;
    /// negative to start before the road's origin, e.g. `−0.5 V` so that the
    /// front axle reaches a bump at 0 after 0.5 s).
    pub fn new(
        road: R,
        speed: Speed,
        axle_positions_m: Vec<f64>,
        front_start_m: f64,
    ) -> Result<Self, RoadError> {
        let track = vec![0; axle_positions_m.len()];
        Self::with_tracks(vec![road], track, speed, axle_positions_m, front_start_m)
    }

    /// A road of several tracks (left and right, MODEL.md §6): axle `j`
    /// runs on `roads[track[j]]`. Otherwise as [`AxleInputs::new`].
    ///
    /// # Errors
    /// Those of [`AxleInputs::new`]; [`RoadError::Length`] if `track` and
    /// the positions differ in length, [`RoadError::Track`] for a track
    /// index without a road.
    pub fn with_tracks(
        roads: Vec<R>,
        track: Vec<usize>,
        speed: Speed,
        axle_positions_m: Vec<f64>,
        front_start_m: f64,
    ) -> Result<Self, RoadError> {
        if track.len() != axle_positions_m.len() {
            return Err(RoadError::Length {
                field: "track of each axle",
                found: track.len(),
                expected: axle_positions_m.len(),
            });
        }
        if let Some((index, &t)) = track.iter().enumerate().find(|(_, &t)| t >= roads.len()) {
            return Err(RoadError::Track {
                index,
                track: t,
                tracks: roads.len(),
            });
        }
        if axle_positions_m.is_empty() {
            return Err(RoadError::Empty {
                field: "axle positions",
            });
        }
        if let Some((index, &value)) = axle_positions_m
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(RoadError::AxlePosition { index, value });
        }
        if !front_start_m.is_finite() {
            return Err(RoadError::NotFinite {
                field: "front axle start position",
                value: front_start_m,
                unit: "m",
            });
        }
        Ok(Self {
            roads,
            track,
            speed,
            axles: axle_positions_m,
            front_start: front_start_m,
        })
    }

    /// The road profile (of the first track).
    pub fn road(&self) -> &R {
        &self.roads[0]
    }

    /// The profile of every track.
    pub fn roads(&self) -> &[R] {
        &self.roads
    }

    /// The track axle `axle` runs on.
    pub fn track(&self, axle: usize) -> Option<usize> {
        self.track.get(axle).copied()
    }

    /// The speed.
    pub fn speed(&self) -> Speed {
        self.speed
    }

    /// Axle distances behind the front axle (m).
    pub fn axle_positions(&self) -> &[f64] {
        &self.axles
    }

    /// Number of axles.
    pub fn axle_count(&self) -> usize {
        self.axles.len()
    }

    /// Road position of the front axle at `t = 0` (m).
    pub fn front_start(&self) -> f64 {
        self.front_start
    }

    /// Road position (m) of axle `axle` at time `t` (s); `None` for an unknown axle.
    pub fn position(&self, axle: usize, t: f64) -> Option<f64> {
        let xj = *self.axles.get(axle)?;
        Some(self.front_start + self.speed.mps() * t - xj)
    }

    /// Time (s) at which axle `axle` is at road position `x` (m).
    pub fn arrival_time(&self, axle: usize, x: f64) -> Option<f64> {
        let xj = *self.axles.get(axle)?;
        Some((x + xj - self.front_start) / self.speed.mps())
    }

    /// Road height and velocity under axle `axle` at time `t` (s).
    pub fn input(&self, axle: usize, t: f64) -> Option<RoadInput> {
        let x = self.position(axle, t)?;
        let (height, slope) = self.roads[self.track[axle]].height_and_slope(x);
        Some(RoadInput {
            height,
            velocity: self.speed.mps() * slope,
        })
    }

    /// Writes the input under every axle at time `t` (s) into `out`, whose
    /// length must equal the number of axles. Does not allocate.
    #[inline]
    pub fn inputs_into(&self, t: f64, out: &mut [RoadInput]) -> Result<(), RoadError> {
        if out.len() != self.axles.len() {
            return Err(RoadError::Length {
                field: "road input buffer",
                found: out.len(),
                expected: self.axles.len(),
            });
        }
        let v = self.speed.mps();
        let x_front = self.front_start + v * t;
        for ((o, &xj), &k) in out.iter_mut().zip(&self.axles).zip(&self.track) {
            let (height, slope) = self.roads[k].height_and_slope(x_front - xj);
            *o = RoadInput {
                height,
                velocity: v * slope,
            };
        }
        Ok(())
    }

    /// Times (s) in the open interval `(t_start, t_end)` at which some axle
    /// passes a kink of the road (e.g. each axle's entry into and exit from a
    /// bump), sorted and without duplicates: the integrator's breakpoints.
    pub fn breakpoints(&self, t_start: f64, t_end: f64) -> Vec<f64> {
        let kinks: Vec<Vec<f64>> = self.roads.iter().map(|r| r.kinks()).collect();
        let kinks = &kinks;
        let mut times: Vec<f64> = (0..self.axles.len())
            .flat_map(|j| {
                kinks[self.track[j]]
                    .iter()
                    .filter_map(move |&x| self.arrival_time(j, x))
            })
            .filter(|&t| t > t_start && t < t_end)
            .collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        times
    }
}
