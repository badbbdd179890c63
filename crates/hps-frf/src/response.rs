//! The result of a frequency sweep: the complex response laid out
//! `[output][input][frequency]` (python-control's layout) with its grid, the
//! named signals and the method that computed it.

use faer::c64;
use hps_lti::Signal;

use crate::error::FrfError;
use crate::evaluator::{FrfMethod, Verification};
use crate::grid::FrequencyGrid;

/// `G(jω)` of a model on a [`FrequencyGrid`]. Entry `(o, i)` is the response
/// of output `o` to input `i`, in the output's unit per the input's unit
/// (e.g. N/m for tyre force per road displacement).
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyResponse {
    grid: FrequencyGrid,
    outputs: Vec<Signal>,
    inputs: Vec<Signal>,
    /// `[output][input][frequency]`, flattened.
    data: Vec<c64>,
    verification: Verification,
}

impl FrequencyResponse {
    pub(crate) fn new(
        grid: FrequencyGrid,
        outputs: Vec<Signal>,
        inputs: Vec<Signal>,
        data: Vec<c64>,
        verification: Verification,
    ) -> Self {
        debug_assert_eq!(data.len(), outputs.len() * inputs.len() * grid.len());
        FrequencyResponse {
            grid,
            outputs,
            inputs,
            data,
            verification,
        }
    }

    /// The frequencies.
    pub fn grid(&self) -> &FrequencyGrid {
        &self.grid
    }

    /// The angular frequencies, rad/s.
    pub fn omega(&self) -> &[f64] {
        self.grid.omega()
    }

    /// The frequencies, Hz.
    pub fn freq_hz(&self) -> Vec<f64> {
        self.grid.freq_hz()
    }

    /// The output signals (first index).
    pub fn outputs(&self) -> &[Signal] {
        &self.outputs
    }

    /// The input signals (second index).
    pub fn inputs(&self) -> &[Signal] {
        &self.inputs
    }

    /// The method that computed the response (for reports).
    pub fn method(&self) -> FrfMethod {
        self.verification.method
    }

    /// How the method was chosen and checked.
    pub fn verification(&self) -> &Verification {
        &self.verification
    }

    /// How many ports were closed by their exact impedance (0 for a plain
    /// rational response), for reports ("exact impedance closed at N ports").
    pub fn closed_ports(&self) -> usize {
        self.verification.closed_ports
    }

    /// The whole response, `[output][input][frequency]` flattened: entry
    /// `(o, i, k)` is at `(o · n_inputs + i) · n_freq + k`.
    pub fn as_slice(&self) -> &[c64] {
        &self.data
    }

    /// `(output, input)` indices of the named signals.
    pub fn index_of(
        &self,
        output_name: &str,
        input_name: &str,
    ) -> Result<(usize, usize), FrfError> {
        let o = self
            .outputs
            .iter()
            .position(|s| s.name == output_name)
            .ok_or_else(|| FrfError::UnknownOutput(output_name.to_owned()))?;
        let i = self
            .inputs
            .iter()
            .position(|s| s.name == input_name)
            .ok_or_else(|| FrfError::UnknownInput(input_name.to_owned()))?;
        Ok((o, i))
    }

    /// The unit of entry `(output, input)`, e.g. `N/m`.
    ///
    /// # Panics
    /// If an index is out of range (a programming error, like slice indexing).
    pub fn unit(&self, output: usize, input: usize) -> String {
        format!("{}/{}", self.outputs[output].unit, self.inputs[input].unit)
    }

    /// `G_{output,input}(jω)` at every grid frequency, in [`FrequencyResponse::unit`].
    ///
    /// # Panics
    /// If an index is out of range (a programming error, like slice indexing).
    pub fn get(&self, output: usize, input: usize) -> &[c64] {
        assert!(
            output < self.outputs.len() && input < self.inputs.len(),
            "index ({output}, {input}) out of range"
        );
        let nf = self.grid.len();
        let start = (output * self.inputs.len() + input) * nf;
        &self.data[start..start + nf]
    }

    /// `|G|` at every grid frequency, in [`FrequencyResponse::unit`].
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn magnitude(&self, output: usize, input: usize) -> Vec<f64> {
        self.get(output, input).iter().map(|z| z.norm()).collect()
    }

    /// `20 log10 |G|`, dB relative to 1 [`FrequencyResponse::unit`]
    /// (−∞ where `G = 0`).
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn db(&self, output: usize, input: usize) -> Vec<f64> {
        self.get(output, input)
            .iter()
            .map(|z| 20.0 * z.norm().log10())
            .collect()
    }

    /// The phase of `G`, degrees, unwrapped by [`unwrap_phase_deg`]'s rule.
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn phase_unwrapped_deg(&self, output: usize, input: usize) -> Vec<f64> {
        unwrap_phase_deg(self.get(output, input))
    }
}

/// The phase of each value, degrees, unwrapped: the first value gets its
/// principal value in (−180°, 180°]; each next value gets the phase within
/// ±180° of its predecessor's (a jump of exactly 180° goes up). Zero values
/// have phase 0°.
pub fn unwrap_phase_deg(values: &[c64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(values.len());
    for z in values {
        let principal = principal_deg(z.im.atan2(z.re).to_degrees());
        let phase = match out.last() {
            None => principal,
            Some(&prev) => prev + principal_deg(principal - prev),
        };
        out.push(phase);
    }
    out
}

/// `x` shifted by a multiple of 360° into (−180°, 180°].
fn principal_deg(x: f64) -> f64 {
    let y = x - 360.0 * (x / 360.0).round();
    if y <= -180.0 {
        y + 360.0
    } else if y > 180.0 {
        y - 360.0
    } else {
        y
    }
}

/// The name of the transfer function from input `j` to output `i`
/// (1-based) of an `n`-input (or output) matrix, as hps names a vehicle's
/// `G_ij` (tyre force per road input): `G23` while every index has one
/// digit, `G2_11` from ten on, so that no two names coincide (`G111` could
/// be G1,11 or G11,1).
pub fn transfer_name(i: usize, j: usize, n: usize) -> String {
    if n <= 9 {
        format!("G{i}{j}")
    } else {
        format!("G{i}_{j}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_follows_the_documented_starting_rule() {
        // Reference: the rule itself, worked by hand. −1 + (−0)j has atan2 =
        // −180°, whose principal value is +180°; then −90° + ... continues
        // within ±180° of the previous point.
        let z = |deg: f64| c64::from_polar(1.0, deg.to_radians());
        let first = unwrap_phase_deg(&[c64::new(-1.0, -0.0)]);
        assert_eq!(first, vec![180.0]);
        let seq: Vec<c64> = [170.0, -170.0, -100.0, 10.0, 100.0].map(z).to_vec();
        let want = [170.0, 190.0, 260.0, 370.0, 460.0];
        for (got, want) in unwrap_phase_deg(&seq).iter().zip(want) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
    }
}
