//! The frequency-domain model of a vehicle, exact for every conductor law
//! (MODEL.md §3.5a): a rational state space from hps-linear, with the
//! conductors of `unsteady` dynamics closed by their exact (Womersley)
//! impedance through hps-frf's ports, a small solve per frequency. Every
//! frequency-domain analysis (FRFs, spectral DLSC, the stochastic fixed
//! point) builds its evaluator here, so none of them sees the fitted
//! weighting-function states (those serve the time domain and the export).

use hps_frf::{FrequencyGrid, FrfEvaluator, FrfOptions, Port, PortClosure};
use hps_linear::{
    linearise_equivalent, linearise_ports_equivalent, EquivalentResistances, Linearisation,
    OutputSet, ValveLinearisation,
};
use hps_lti::StateSpace;
use hps_model::Model;

use crate::StudyError;

/// A linear model prepared for exact frequency responses.
pub struct ExactModel {
    /// The rational part: the inertance form with one port per unsteady
    /// conductor (inputs and outputs after the requested ones), or the plain
    /// linearisation when no conductor is unsteady.
    pub linearisation: Linearisation,
    /// The requested outputs (rows of `linearisation.state_space`), in order.
    rows: Vec<usize>,
    /// The closure of the ports (empty without unsteady conductors).
    closure: PortClosure,
}

impl ExactModel {
    /// Linearises `model` under `valve` with `outputs`, keeping the rows
    /// `rows` of the outputs (all when `None`).
    ///
    /// # Errors
    /// Those of the linearisation.
    pub fn new(
        model: &Model,
        valve: &ValveLinearisation,
        outputs: OutputSet,
        rows: Option<&[usize]>,
    ) -> Result<Self, StudyError> {
        Self::with_equivalent(model, &valve.equivalent(model)?, outputs, rows)
    }

    /// [`ExactModel::new`] with the linearisation's resistances already
    /// computed (from [`ValveLinearisation::equivalent`] on `model`).
    ///
    /// # Errors
    /// Those of the linearisation.
    pub fn with_equivalent(
        model: &Model,
        equivalent: &EquivalentResistances,
        outputs: OutputSet,
        rows: Option<&[usize]>,
    ) -> Result<Self, StudyError> {
        let unsteady = !model.layout.unsteady.is_empty();
        let lin = if unsteady {
            linearise_ports_equivalent(model, equivalent, outputs)?
        } else {
            linearise_equivalent(model, equivalent, outputs)?
        };
        let n_requested = lin.state_space.n_outputs() - lin.ports.len();
        let rows: Vec<usize> = match rows {
            Some(r) => r.to_vec(),
            None => (0..n_requested).collect(),
        };
        let ports = lin
            .ports
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let law = model.conductors[p.conductor].law.clone();
                Port::new(p.input, rows.len() + k, move |w| law.unsteady_excess(w))
            })
            .collect();
        Ok(ExactModel {
            closure: PortClosure::new(ports)?,
            rows,
            linearisation: lin,
        })
    }

    /// The state space the evaluator works on: the requested rows, then the
    /// port outputs.
    pub fn rational(&self) -> StateSpace {
        let ss = &self.linearisation.state_space;
        let mut rows = self.rows.clone();
        rows.extend(self.linearisation.ports.iter().map(|p| p.output));
        if rows.len() == ss.n_outputs() && rows.iter().enumerate().all(|(i, r)| i == *r) {
            ss.clone()
        } else {
            ss.select_outputs(&rows)
        }
    }

    /// Number of ports closed by the exact impedance.
    pub fn n_ports(&self) -> usize {
        self.closure.len()
    }

    /// An evaluator of the exact response (default options).
    ///
    /// # Errors
    /// Those of the evaluator's construction.
    pub fn evaluator(&self) -> Result<FrfEvaluator, StudyError> {
        let ss = self.rational();
        Ok(if self.closure.is_empty() {
            FrfEvaluator::new(&ss)?
        } else {
            FrfEvaluator::with_ports(&ss, &self.closure, &FrfOptions::default())?
        })
    }

    /// An evaluator checked for a sweep over `grid`.
    ///
    /// # Errors
    /// Those of the evaluator's construction.
    pub fn evaluator_for_grid(&self, grid: &FrequencyGrid) -> Result<FrfEvaluator, StudyError> {
        let ss = self.rational();
        let options = FrfOptions::default();
        Ok(if self.closure.is_empty() {
            FrfEvaluator::for_grid(&ss, grid, &options)?
        } else {
            FrfEvaluator::for_grid_with_ports(&ss, &self.closure, grid, &options)?
        })
    }
}
