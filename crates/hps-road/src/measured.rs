//! A measured road: `distance_m,height_m` points from CSV text, interpolated by a monotone cubic (PCHIP) with its slope.

use crate::error::{CsvError, RoadError};
use crate::hermite::hermite;
use crate::RoadProfile;

/// A road given by measured points `(x_i, z_i)`, `x_i` strictly increasing.
///
/// **Interpolation:** piecewise-cubic Hermite with Fritsch–Carlson
/// (Fritsch & Butland) monotone slopes, as MATLAB's and SciPy's `pchip`: C¹,
/// no overshoot between points, exact for straight lines. The slope is the
/// derivative of the interpolant.
///
/// **Outside the measured range** the road is flat at the end heights:
/// `z = z_first` for `x < x_first`, `z = z_last` for `x > x_last`, slope 0.
/// The slope may jump at the two ends, which are therefore the profile's
/// [`RoadProfile::kinks`]. Heights are used as given: subtract the first
/// height beforehand if the vehicle's static equilibrium is on `z = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredRoad {
    x: Vec<f64>,
    z: Vec<f64>,
    /// Interpolant slopes at the points (m/m).
    d: Vec<f64>,
}

impl MeasuredRoad {
    /// The header the CSV must start with.
    pub const HEADER: &'static str = "distance_m,height_m";

    /// The header of a two-track road (MODEL.md §6).
    pub const TWO_TRACK_HEADER: &'static str = "distance_m,left_height_m,right_height_m";

    /// Parses CSV text: a header line `distance_m,height_m`, then one
    /// `distance,height` pair (m, m) per line. Blank lines and comments (from
    /// `#` to the end of the line) are ignored; spaces around fields are
    /// allowed. At least two points, finite, distances strictly increasing.
    /// Errors name the line (from 1), the column and the value.
    pub fn from_csv(text: &str) -> Result<Self, CsvError> {
        let mut tracks = Self::tracks_from_csv(text)?;
        if tracks.len() != 1 {
            let line = text
                .lines()
                .position(|l| !l.split('#').next().unwrap_or("").trim().is_empty())
                .map_or(1, |i| i + 1);
            return Err(CsvError::TwoTracks { line });
        }
        Ok(tracks.remove(0))
    }

    /// Parses a road of one track (header `distance_m,height_m`) or of two
    /// (header `distance_m,left_height_m,right_height_m`: the left and the
    /// right wheel track at the same distances), as [`MeasuredRoad::from_csv`];
    /// one road per height column, left first.
    pub fn tracks_from_csv(text: &str) -> Result<Vec<Self>, CsvError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut header_seen = false;
        let mut columns: Vec<&'static str> = Vec::new();
        let (mut x, mut z) = (Vec::new(), Vec::<Vec<f64>>::new());
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let content = raw.split('#').next().unwrap_or("").trim();
            if content.is_empty() {
                continue;
            }
            let fields: Vec<&str> = content.split(',').map(str::trim).collect();
            if !header_seen {
                columns = match fields.as_slice() {
                    ["distance_m", "height_m"] => vec!["height_m"],
                    ["distance_m", "left_height_m", "right_height_m"] => {
                        vec!["left_height_m", "right_height_m"]
                    }
                    _ => {
                        return Err(CsvError::Header {
                            line,
                            found: raw.to_string(),
                        })
                    }
                };
                z = vec![Vec::new(); columns.len()];
                header_seen = true;
                continue;
            }
            if fields.len() != columns.len() + 1 {
                return Err(CsvError::FieldCount {
                    line,
                    found: fields.len(),
                    expected: columns.len() + 1,
                });
            }
            let xi = parse_field(line, "distance_m", fields[0])?;
            if let Some(&previous) = x.last() {
                if xi <= previous {
                    return Err(CsvError::NotIncreasing {
                        line,
                        value: xi,
                        previous,
                    });
                }
            }
            x.push(xi);
            for (k, column) in columns.iter().enumerate() {
                z[k].push(parse_field(line, column, fields[k + 1])?);
            }
        }
        if !header_seen {
            return Err(CsvError::Empty);
        }
        if x.len() < 2 {
            return Err(CsvError::TooFewPoints { found: x.len() });
        }
        Ok(z.into_iter().map(|zk| Self::build(x.clone(), zk)).collect())
    }

    /// A road from points: distances (m) and heights (m) of equal length ≥ 2,
    /// finite, distances strictly increasing.
    pub fn from_points(distances_m: Vec<f64>, heights_m: Vec<f64>) -> Result<Self, RoadError> {
        if distances_m.len() != heights_m.len() {
            return Err(RoadError::Length {
                field: "heights",
                found: heights_m.len(),
                expected: distances_m.len(),
            });
        }
        if distances_m.len() < 2 {
            return Err(RoadError::Length {
                field: "distances",
                found: distances_m.len(),
                expected: 2,
            });
        }
        let mut previous = f64::NEG_INFINITY;
        for (index, (&distance, &height)) in distances_m.iter().zip(&heights_m).enumerate() {
            if !(distance.is_finite() && height.is_finite() && distance > previous) {
                return Err(RoadError::Point {
                    index,
                    distance,
                    height,
                });
            }
            previous = distance;
        }
        Ok(Self::build(distances_m, heights_m))
    }

    /// Distances of the points (m).
    pub fn distances(&self) -> &[f64] {
        &self.x
    }

    /// Heights of the points (m).
    pub fn heights(&self) -> &[f64] {
        &self.z
    }

    /// First and last measured distance (m).
    pub fn range(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }

    /// PCHIP slopes for validated points.
    fn build(x: Vec<f64>, z: Vec<f64>) -> Self {
        let n = x.len();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|k| (z[k + 1] - z[k]) / h[k]).collect();
        let mut d = vec![0.0; n];
        if n == 2 {
            d[0] = delta[0];
            d[1] = delta[0];
        } else {
            for k in 1..n - 1 {
                let (d0, d1) = (delta[k - 1], delta[k]);
                if d0 * d1 > 0.0 {
                    // Weighted harmonic mean (Fritsch & Butland 1984).
                    let w1 = 2.0 * h[k] + h[k - 1];
                    let w2 = h[k] + 2.0 * h[k - 1];
                    d[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
                }
            }
            d[0] = pchip_end(h[0], h[1], delta[0], delta[1]);
            d[n - 1] = pchip_end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
        }
        Self { x, z, d }
    }
}

/// Shape-preserving one-sided three-point end slope (as SciPy's `pchip`).
fn pchip_end(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if d.signum() != m0.signum() || m0 == 0.0 {
        0.0
    } else if m0.signum() != m1.signum() && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

fn parse_field(line: usize, column: &'static str, text: &str) -> Result<f64, CsvError> {
    let v: f64 = text.parse().map_err(|_| CsvError::NotANumber {
        line,
        column,
        value: text.to_string(),
        unit: "m",
    })?;
    if !v.is_finite() {
        return Err(CsvError::NotFinite {
            line,
            column,
            value: text.to_string(),
            unit: "m",
        });
    }
    Ok(v)
}

impl RoadProfile for MeasuredRoad {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        if !x.is_finite() {
            return (f64::NAN, f64::NAN);
        }
        let last = self.x.len() - 1;
        if x <= self.x[0] {
            return (self.z[0], if x == self.x[0] { self.d[0] } else { 0.0 });
        }
        if x >= self.x[last] {
            return (
                self.z[last],
                if x == self.x[last] { self.d[last] } else { 0.0 },
            );
        }
        // First point strictly greater than x, minus one: x in [x_i, x_{i+1}).
        let i = self.x.partition_point(|&xi| xi <= x) - 1;
        let h = self.x[i + 1] - self.x[i];
        let inv_h = 1.0 / h;
        let theta = (x - self.x[i]) * inv_h;
        hermite(
            theta,
            h,
            inv_h,
            self.z[i],
            self.d[i],
            self.z[i + 1],
            self.d[i + 1],
        )
    }

    fn kinks(&self) -> Vec<f64> {
        let (a, b) = self.range();
        vec![a, b]
    }
}
