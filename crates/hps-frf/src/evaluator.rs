//! The reusable frequency-response evaluator: picks the cheapest method that
//! is accurate for the model (modal, then Hessenberg, then dense LU), verifies
//! it by refinement in the original `A` and `B` (backward error and an
//! estimated forward error, see [`crate::backward`]), and evaluates
//! `G(jω) = C (jωI − A)⁻¹ B + D + jωE` at any frequency, optionally with
//! ports closed by frequency-dependent impedances (see [`crate::ports`]).

use std::cell::RefCell;
use std::fmt;

use faer::{c64, Mat};
use hps_lti::{Signal, StateSpace};

use crate::backward::BackwardCheck;
use crate::condest::inverse_norm1_estimate_by;
use crate::dense::{all_finite, DenseKernel};
use crate::error::FrfError;
use crate::grid::FrequencyGrid;
use crate::hessenberg::{HessenbergKernel, HessenbergScratch};
use crate::modal::{ModalFailure, ModalKernel, ModalScratch, ModalStates};
use crate::poles::light_modes;
use crate::ports::{ClosedPorts, PortClosure, PortScratch};

/// How a frequency response was computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FrfMethod {
    /// Eigendecomposition `A = V Λ V⁻¹`; O(n·p·m) per frequency.
    Modal,
    /// Hessenberg reduction `A = Q H Qᵀ` (Laub, SLICOT `tb05ad`); O(n²·m) per frequency.
    Hessenberg,
    /// Dense complex LU of `jωI − A`; O(n³) per frequency.
    Dense,
}

impl FrfMethod {
    /// Short lower-case name for reports: `modal`, `hessenberg`, `dense`.
    pub fn name(self) -> &'static str {
        match self {
            FrfMethod::Modal => "modal",
            FrfMethod::Hessenberg => "hessenberg",
            FrfMethod::Dense => "dense",
        }
    }

    /// The next, slower but more robust method.
    fn fallback(self) -> Option<FrfMethod> {
        match self {
            FrfMethod::Modal => Some(FrfMethod::Hessenberg),
            FrfMethod::Hessenberg => Some(FrfMethod::Dense),
            FrfMethod::Dense => None,
        }
    }
}

impl fmt::Display for FrfMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a method was tried and not used.
#[derive(Clone, Debug, PartialEq)]
pub enum Rejection {
    /// faer's eigenvalue iteration did not converge.
    EigenFailed,
    /// The eigenvector matrix is too ill conditioned (1-norm condition
    /// estimate, columns scaled to unit length; infinite if singular).
    IllConditioned { condition: f64 },
    /// At a check frequency (rad/s) the method's estimated forward error
    /// exceeded what is accepted there, or its states' backward error was too
    /// large for that estimate, or its response disagreed with `C X + D + jωE`
    /// of its own states (see [`Verification`]), all -.
    Inaccurate {
        omega: f64,
        backward_error: f64,
        forward_error: f64,
        output_discrepancy: f64,
    },
}

/// What was checked before a method was accepted. With ports closed
/// ([`FrfEvaluator::with_ports`]) the method choice and its checks are those
/// of the rational kernel of the augmented model (ports included), and
/// [`Verification::closed_ports`] is nonzero.
#[derive(Clone, Debug, PartialEq)]
pub struct Verification {
    /// The method used (for the rational kernel).
    pub method: FrfMethod,
    /// Frequencies at which the method was checked, rad/s (empty for
    /// [`FrfMethod::Dense`], which is backward stable by construction; a
    /// frequency where `jωI − A` is singular is left out).
    pub checked_omega: Vec<f64>,
    /// Largest normwise backward error there of the method's states
    /// `X ≈ (jωI − A)⁻¹ B`, per input column in the ∞-norm (see
    /// [`crate::backward`]): the states are the exact ones of a model whose
    /// `jωI − A` and `B` are perturbed by this much, relatively, -. A check
    /// needs it below 1e-8, where the forward estimate below is first order.
    pub max_backward_error: f64,
    /// Largest estimated forward error of `G` there: `‖C δ‖_F` of the
    /// refinement correction `δ = (jωI − A)⁻¹ r` that the method computes from
    /// its own residual `r`, relative to `‖G‖`, or to 1e-6 `(‖C‖‖X‖ +
    /// ‖D + jωE‖)` where `G` is smaller than that, -. A check passes if it is
    /// below the tolerance, or below `κ₁(jωI − A) ε` relative to that scale
    /// (`κ₁` estimated with the method's own solves), which no method beats.
    pub max_forward_error: f64,
    /// Largest discrepancy there between the method's response and
    /// `C X + D + jωE` of its own states (Frobenius norm, relative to
    /// `‖C‖‖X‖ + ‖D + jωE‖`), -; checked against the tolerance.
    pub max_output_discrepancy: f64,
    /// 1-norm condition estimate of the eigenvector matrix (unit columns),
    /// if the eigendecomposition was computed, -.
    pub eigenvector_condition: Option<f64>,
    /// The methods tried before, each with the reason it was not used.
    pub rejected: Vec<(FrfMethod, Rejection)>,
    /// How many ports were closed by their exact impedance `δ_k(ω)` (0 for
    /// a plain rational response).
    pub closed_ports: usize,
    /// Largest condition number `(1 + ‖G_qw Δ‖₁) ‖(I + G_qw Δ)⁻¹‖₁` of the
    /// port loop at the check frequencies (the closed response is about this
    /// much less accurate than the rational kernel; infinite if the loop was
    /// singular there, 0 without ports), -.
    pub port_loop_condition: f64,
}

/// Settings of the method choice. Defaults: start with the modal method,
/// accept eigenvector condition estimates up to 1e6, require an estimated
/// forward error of at most 1e-10 at the checks (or what rounding leaves),
/// check at up to 4 lightly damped poles.
#[derive(Clone, Debug, PartialEq)]
pub struct FrfOptions {
    /// The first method tried; the fallbacks follow (modal → Hessenberg →
    /// dense). Default [`FrfMethod::Modal`].
    pub first_method: FrfMethod,
    /// Largest accepted 1-norm condition estimate of the eigenvector matrix
    /// for the modal method, -. Default 1e6 (the modal error grows like this
    /// times the rounding unit).
    pub modal_condition_limit: f64,
    /// Largest accepted forward error estimate (and output discrepancy) at
    /// the check frequencies, -. Default 1e-10.
    pub tolerance: f64,
    /// How many of the least damped poles get a check at their damped
    /// frequency (each check costs O(n²·m)). Default 4.
    pub pole_checks: usize,
}

impl Default for FrfOptions {
    fn default() -> Self {
        FrfOptions {
            first_method: FrfMethod::Modal,
            modal_condition_limit: 1e6,
            tolerance: 1e-10,
            pole_checks: 4,
        }
    }
}

impl FrfOptions {
    fn validate(&self) -> Result<(), FrfError> {
        for (name, value) in [
            ("modal_condition_limit", self.modal_condition_limit),
            ("tolerance", self.tolerance),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(FrfError::Option { name, value });
            }
        }
        Ok(())
    }
}

#[derive(Clone, Debug)]
enum Kernel {
    Modal(ModalKernel),
    Hessenberg(HessenbergKernel),
    Dense(DenseKernel),
}

/// Reusable working storage for [`FrfEvaluator::eval_with`], so that repeated
/// evaluations do not allocate.
#[derive(Clone, Debug, Default)]
pub struct FrfScratch {
    /// The last response, p × m row-major (with ports: the closed response).
    pub(crate) g: Vec<c64>,
    /// With ports: the rational response of the augmented model,
    /// (p + k) × (m + k) row-major.
    full: Vec<c64>,
    modal: ModalScratch,
    hessenberg: HessenbergScratch,
    port: PortScratch,
}

/// A model prepared for cheap repeated evaluation of
/// `G(jω) = C (jωI − A)⁻¹ B + D + jωE` at arbitrary ω (rad/s).
///
/// Built once per model (one O(n³) reduction plus a few O(n²) checks),
/// then each evaluation costs O(n·p·m) (modal) or O(n²·m) (Hessenberg).
/// It is `Sync`: share it between threads, one [`FrfScratch`] per thread.
///
/// Built with a [`PortClosure`] ([`FrfEvaluator::with_ports`],
/// [`FrfEvaluator::for_grid_with_ports`]) it evaluates the closed model
/// `G_yu − G_yw Δ (I + G_qw Δ)⁻¹ G_qu` instead (see [`crate::ports`]): the
/// port inputs and outputs are removed from [`FrfEvaluator::inputs`] and
/// [`FrfEvaluator::outputs`], the other signals keep their order.
#[derive(Clone, Debug)]
pub struct FrfEvaluator {
    kernel: Kernel,
    /// Outputs and inputs of the rational kernel (ports included).
    n_outputs: usize,
    n_inputs: usize,
    /// `D`, p × m row-major, in the unit of the response.
    d: Vec<f64>,
    /// `E`, p × m row-major, response unit times s.
    e: Vec<f64>,
    /// The signals of the evaluated response (without the ports).
    outputs: Vec<Signal>,
    inputs: Vec<Signal>,
    poles: Vec<c64>,
    verification: Verification,
    /// The ports closed after the rational kernel, if any.
    ports: Option<ClosedPorts>,
}

/// Which frequencies an evaluator is checked at: its own choice, a given
/// grid's, or an automatic grid built from its eigenvalues.
#[derive(Clone, Copy)]
enum GridSpec<'a> {
    None,
    Given(&'a FrequencyGrid),
    Auto {
        from_hz: f64,
        to_hz: f64,
        points: usize,
    },
}

impl FrfEvaluator {
    /// Prepares `model` with the default [`FrfOptions`], checking the chosen
    /// method at the damped frequencies of its least damped poles and at the
    /// smallest and largest pole magnitudes.
    pub fn new(model: &StateSpace) -> Result<Self, FrfError> {
        Self::with_options(model, &FrfOptions::default())
    }

    /// Like [`FrfEvaluator::new`] with explicit options.
    pub fn with_options(model: &StateSpace, options: &FrfOptions) -> Result<Self, FrfError> {
        Self::build(model, options, GridSpec::None).map(|(ev, _)| ev)
    }

    /// Prepares `model` for a sweep over `grid`: the checks are at the grid's
    /// ends and middle and at the grid points nearest to the least damped poles.
    pub fn for_grid(
        model: &StateSpace,
        grid: &FrequencyGrid,
        options: &FrfOptions,
    ) -> Result<Self, FrfError> {
        Self::build(model, options, GridSpec::Given(grid)).map(|(ev, _)| ev)
    }

    /// [`FrequencyGrid::auto`] and [`FrfEvaluator::for_grid`] on it in one:
    /// the grid refined at the eigenvalues of the evaluator's own
    /// eigendecomposition, so that `A`'s eigenvalues are computed once (at
    /// n = 1000 they cost as much as the rest of the setup).
    pub fn for_auto_grid(
        model: &StateSpace,
        from_hz: f64,
        to_hz: f64,
        points: usize,
        options: &FrfOptions,
    ) -> Result<(Self, FrequencyGrid), FrfError> {
        let spec = GridSpec::Auto {
            from_hz,
            to_hz,
            points,
        };
        let (ev, grid) = Self::build(model, options, spec)?;
        Ok((ev, grid.expect("an automatic grid is returned")))
    }

    /// Prepares `model` (the rational, augmented model: ports included) and
    /// closes the ports of `closure`, each `w_k = −δ_k(ω) q_k`. The rational
    /// kernel is chosen and verified exactly as by
    /// [`FrfEvaluator::with_options`], on the whole augmented model; the
    /// evaluations then return the closed `p × m` response. An error names a
    /// port index that is out of range for `model`.
    pub fn with_ports(
        model: &StateSpace,
        closure: &PortClosure,
        options: &FrfOptions,
    ) -> Result<Self, FrfError> {
        Self::build_closed(model, closure, options, None)
    }

    /// [`FrfEvaluator::with_ports`] with the checks of
    /// [`FrfEvaluator::for_grid`] for a sweep over `grid`.
    pub fn for_grid_with_ports(
        model: &StateSpace,
        closure: &PortClosure,
        grid: &FrequencyGrid,
        options: &FrfOptions,
    ) -> Result<Self, FrfError> {
        Self::build_closed(model, closure, options, Some(grid))
    }

    fn build_closed(
        model: &StateSpace,
        closure: &PortClosure,
        options: &FrfOptions,
        grid: Option<&FrequencyGrid>,
    ) -> Result<Self, FrfError> {
        // The indices first: a bad closure fails before any O(n³) work.
        let ports = ClosedPorts::new(closure.clone(), model.n_inputs(), model.n_outputs())?;
        let spec = grid.map_or(GridSpec::None, GridSpec::Given);
        let (mut ev, _) = Self::build(model, options, spec)?;
        if ports.len() == 0 {
            return Ok(ev);
        }
        // The conditioning of the loop at the kernel's check frequencies
        // (for the dense kernel, those it would have been checked at) where
        // the rational response exists.
        let mut scratch = FrfScratch::default();
        let port_loop_condition = check_frequencies(&ev.poles, grid, options.pole_checks)
            .into_iter()
            .filter_map(|omega| {
                ev.eval_into(omega, &mut scratch).ok()?;
                Some(ports.loop_condition(omega, &scratch.g, &mut scratch.port))
            })
            .fold(0.0, f64::max);
        ev.outputs = ports
            .kept_outputs()
            .iter()
            .map(|&i| model.outputs()[i].clone())
            .collect();
        ev.inputs = ports
            .kept_inputs()
            .iter()
            .map(|&j| model.inputs()[j].clone())
            .collect();
        ev.verification.closed_ports = ports.len();
        ev.verification.port_loop_condition = port_loop_condition;
        ev.ports = Some(ports);
        Ok(ev)
    }

    /// The evaluator, and the grid when `grid` asks for an automatic one.
    fn build(
        model: &StateSpace,
        options: &FrfOptions,
        grid: GridSpec<'_>,
    ) -> Result<(Self, Option<FrequencyGrid>), FrfError> {
        options.validate()?;
        // A bad grid request fails before any O(n³) work.
        let log_grid = match grid {
            GridSpec::Auto {
                from_hz,
                to_hz,
                points,
            } => Some(FrequencyGrid::log_hz(from_hz, to_hz, points)?),
            _ => None,
        };
        let (p, m) = (model.n_outputs(), model.n_inputs());
        let row_major = |x: &Mat<f64>| {
            (0..p)
                .flat_map(|i| (0..m).map(move |j| x[(i, j)]))
                .collect::<Vec<f64>>()
        };
        let n = model.n_states();
        let mut rejected = Vec::new();
        let mut condition = None;

        // The eigendecomposition is needed for the modal method, and the
        // eigenvalues for choosing the check frequencies in any case.
        let mut eig = None;
        let auto = log_grid.is_some();
        let eigenvalues = || -> Result<Vec<c64>, FrfError> {
            match model.a().eigenvalues() {
                Ok(p) => Ok(p),
                // An automatic grid needs them (as FrequencyGrid::auto).
                Err(_) if auto => Err(FrfError::Eigenvalues),
                Err(_) => Ok(Vec::new()),
            }
        };
        let poles: Vec<c64> = if n == 0 {
            Vec::new()
        } else if options.first_method == FrfMethod::Modal {
            match model.a().eigen() {
                Ok(e) => {
                    let poles = (0..n).map(|k| e.S()[k]).collect();
                    eig = Some(e);
                    poles
                }
                Err(_) => {
                    rejected.push((FrfMethod::Modal, Rejection::EigenFailed));
                    eigenvalues()?
                }
            }
        } else {
            eigenvalues()?
        };
        let auto_grid = log_grid.map(|g| {
            if n == 0 {
                g
            } else {
                g.refined_near_poles(&poles)
            }
        });
        let grid = match grid {
            GridSpec::Given(g) => Some(g),
            GridSpec::Auto { .. } => auto_grid.as_ref(),
            GridSpec::None => None,
        };
        let checks = check_frequencies(&poles, grid, options.pole_checks);
        let dense = DenseKernel::new(model);
        let unchecked = |method, condition, rejected| Verification {
            method,
            checked_omega: Vec::new(),
            max_backward_error: 0.0,
            max_forward_error: 0.0,
            max_output_discrepancy: 0.0,
            eigenvector_condition: condition,
            rejected,
            closed_ports: 0,
            port_loop_condition: 0.0,
        };
        let mut ev = FrfEvaluator {
            kernel: Kernel::Dense(dense.clone()),
            n_outputs: p,
            n_inputs: m,
            d: row_major(model.d()),
            e: row_major(model.e()),
            outputs: model.outputs().to_vec(),
            inputs: model.inputs().to_vec(),
            poles,
            ports: None,
            verification: unchecked(FrfMethod::Dense, None, Vec::new()),
        };
        // With no dynamics G = D + jωE exactly, and the dense kernel is trivial.
        let first = if n == 0 {
            FrfMethod::Dense
        } else {
            options.first_method
        };
        let backward = BackwardCheck::new(model.a(), model.b());
        let b_complex = Mat::from_fn(n, m, |i, j| c64::new(model.b()[(i, j)], 0.0));
        let mut method = Some(first);
        let mut scratch = FrfScratch::default();
        while let Some(candidate) = method {
            // The kernel, and what gives its states X at a check frequency.
            let (kernel, basis) = match candidate {
                FrfMethod::Modal => match eig.as_ref() {
                    None => {
                        method = candidate.fallback();
                        continue;
                    }
                    Some(e) => match ModalKernel::new(model, e, options.modal_condition_limit) {
                        Ok((k, c, basis)) => {
                            condition = Some(c);
                            (Kernel::Modal(k), Basis::Modal(Box::new(basis)))
                        }
                        Err(ModalFailure::IllConditioned(c)) => {
                            condition = Some(c);
                            rejected.push((candidate, Rejection::IllConditioned { condition: c }));
                            method = candidate.fallback();
                            continue;
                        }
                    },
                },
                FrfMethod::Hessenberg => {
                    let (k, q) = HessenbergKernel::new(model.a(), model.b(), model.c());
                    (Kernel::Hessenberg(k), Basis::Hessenberg(q))
                }
                FrfMethod::Dense => {
                    ev.kernel = Kernel::Dense(dense);
                    ev.verification = unchecked(candidate, condition, rejected);
                    return Ok((ev, auto_grid));
                }
            };
            ev.kernel = kernel;
            let (mut max_backward_error, mut max_forward_error) = (0.0_f64, 0.0_f64);
            let mut max_output_discrepancy = 0.0_f64;
            let mut checked_omega = Vec::with_capacity(checks.len());
            let mut failed = None;
            for &omega in &checks {
                // The candidate's own solves of (jωI − A) X = R and of
                // (jωI − A)ᴴ X = R.
                let hs = RefCell::new(HessenbergScratch::default());
                let solve = |r: &Mat<c64>, adjoint: bool| match (&basis, &ev.kernel) {
                    (Basis::Modal(b), _) if adjoint => Some(b.solve_adjoint_any(omega, r)),
                    (Basis::Modal(b), _) => Some(b.solve_any(omega, r)),
                    (Basis::Hessenberg(q), Kernel::Hessenberg(k)) => {
                        k.solve_any(q, omega, r, adjoint, &mut hs.borrow_mut())
                    }
                    _ => unreachable!("a Hessenberg basis belongs to a Hessenberg kernel"),
                };
                let x = match &basis {
                    Basis::Modal(b) => Some(b.states(omega)),
                    Basis::Hessenberg(_) => solve(&b_complex, false),
                };
                let response = ev.eval_into(omega, &mut scratch);
                let usable = x.as_ref().is_some_and(all_finite) && response.is_ok();
                // A check frequency where jωI − A is singular (a pole on the
                // axis) has no response to check: the dense LU says which.
                if !usable && dense.solve(omega).is_none() {
                    continue;
                }
                let outcome = match (x, usable) {
                    (Some(x), true) => {
                        let (r, backward_error) = backward.residual(omega, &x);
                        let scale = dense.c_norm() * x.norm_l2() + ev.feedthrough_norm(omega);
                        let g_norm = frobenius(&scratch.g);
                        let denominator = g_norm.max(CANCELLATION_FLOOR * scale);
                        // ‖C δ‖ of the refinement correction δ, the candidate's
                        // own solve of its residual.
                        let correction = match solve(&r, false) {
                            Some(d) if all_finite(&d) => {
                                let mut cd = vec![c64::new(0.0, 0.0); p * m];
                                dense.output(&d, &mut cd);
                                frobenius(&cd)
                            }
                            _ => f64::INFINITY,
                        };
                        let forward_error = ratio(correction, denominator);
                        // Any backward-stable solve is only good to about
                        // κ ε ‖C‖‖X‖: above the tolerance, κ₁(jωI − A) by the
                        // candidate's solves (Hager) says how much more is
                        // allowed (NaN from a failed estimate refuses). Below
                        // it the estimate could not change the outcome, and
                        // is skipped (about 10 ms per check at n = 1000).
                        let allowed = if forward_error <= options.tolerance {
                            options.tolerance
                        } else {
                            let in_place = |adjoint: bool| {
                                move |z: &mut Mat<c64>| {
                                    *z = solve(z, adjoint).unwrap_or_else(|| {
                                        Mat::from_fn(n, 1, |_, _| c64::new(f64::NAN, 0.0))
                                    });
                                }
                            };
                            let condition = backward.matrix_norm1(omega)
                                * inverse_norm1_estimate_by(n, in_place(false), in_place(true));
                            options
                                .tolerance
                                .max(condition * f64::EPSILON * ratio(scale, denominator))
                        };
                        let mut cx = vec![c64::new(0.0, 0.0); p * m];
                        dense.output(&x, &mut cx);
                        ev.add_feedthrough(omega, &mut cx);
                        Check {
                            backward_error,
                            forward_error,
                            allowed,
                            output_discrepancy: ratio(frobenius_diff(&scratch.g, &cx), scale),
                        }
                    }
                    _ => Check::failed(),
                };
                checked_omega.push(omega);
                max_backward_error = max_backward_error.max(outcome.backward_error);
                max_forward_error = max_forward_error.max(outcome.forward_error);
                max_output_discrepancy = max_output_discrepancy.max(outcome.output_discrepancy);
                if !outcome.passes(options.tolerance) {
                    failed = Some(Rejection::Inaccurate {
                        omega,
                        backward_error: outcome.backward_error,
                        forward_error: outcome.forward_error,
                        output_discrepancy: outcome.output_discrepancy,
                    });
                    break;
                }
            }
            let Some(reason) = failed else {
                ev.verification = Verification {
                    method: candidate,
                    checked_omega,
                    max_backward_error,
                    max_forward_error,
                    max_output_discrepancy,
                    eigenvector_condition: condition,
                    rejected,
                    closed_ports: 0,
                    port_loop_condition: 0.0,
                };
                return Ok((ev, auto_grid));
            };
            rejected.push((candidate, reason));
            method = candidate.fallback();
        }
        unreachable!("the dense method is always accepted")
    }

    /// The method in use.
    pub fn method(&self) -> FrfMethod {
        self.verification.method
    }

    /// How the method was chosen and checked.
    pub fn verification(&self) -> &Verification {
        &self.verification
    }

    /// The eigenvalues of `A`, rad/s (empty if faer's iteration failed).
    /// With ports closed these are the poles of the rational model, not of
    /// the closed loop.
    pub fn poles(&self) -> &[c64] {
        &self.poles
    }

    /// The output signals (rows of `G`; with ports closed, without the port
    /// outputs).
    pub fn outputs(&self) -> &[Signal] {
        &self.outputs
    }

    /// The input signals (columns of `G`; with ports closed, without the
    /// port inputs).
    pub fn inputs(&self) -> &[Signal] {
        &self.inputs
    }

    /// How many ports are closed (0 for a plain rational response).
    pub fn closed_ports(&self) -> usize {
        self.verification.closed_ports
    }

    /// Working storage for [`FrfEvaluator::eval_with`].
    pub fn scratch(&self) -> FrfScratch {
        FrfScratch::default()
    }

    /// `G(jω)` at `omega` (rad/s, any finite value) into `out`, which must be
    /// p × m (outputs × inputs). Allocates working storage for the Hessenberg
    /// and dense methods; use [`FrfEvaluator::eval_with`] in loops.
    pub fn eval(&self, omega: f64, out: &mut Mat<c64>) -> Result<(), FrfError> {
        self.eval_with(omega, out, &mut FrfScratch::default())
    }

    /// [`FrfEvaluator::eval`] with reusable working storage.
    pub fn eval_with(
        &self,
        omega: f64,
        out: &mut Mat<c64>,
        scratch: &mut FrfScratch,
    ) -> Result<(), FrfError> {
        let (p, m) = (self.outputs.len(), self.inputs.len());
        if out.nrows() != p || out.ncols() != m {
            return Err(FrfError::OutputShape {
                rows: out.nrows(),
                cols: out.ncols(),
                expected_rows: p,
                expected_cols: m,
            });
        }
        self.eval_into(omega, scratch)?;
        for i in 0..p {
            for j in 0..m {
                out[(i, j)] = scratch.g[i * m + j];
            }
        }
        Ok(())
    }

    /// Evaluates into `scratch.g` (p × m, row-major): the rational response,
    /// or with ports the closed one.
    pub(crate) fn eval_into(&self, omega: f64, scratch: &mut FrfScratch) -> Result<(), FrfError> {
        let FrfScratch {
            g,
            full,
            modal,
            hessenberg,
            port,
        } = scratch;
        match &self.ports {
            None => self.eval_rational(omega, g, modal, hessenberg),
            Some(ports) => {
                self.eval_rational(omega, full, modal, hessenberg)?;
                ports.close(omega, full, g, port)
            }
        }
    }

    /// The rational response (all outputs and inputs of the kernel) into `g`.
    fn eval_rational(
        &self,
        omega: f64,
        g: &mut Vec<c64>,
        modal: &mut ModalScratch,
        hessenberg: &mut HessenbergScratch,
    ) -> Result<(), FrfError> {
        if !omega.is_finite() {
            return Err(FrfError::NonFiniteOmega { omega });
        }
        let pm = self.n_outputs * self.n_inputs;
        g.clear();
        g.resize(pm, c64::new(0.0, 0.0));
        let ok = match &self.kernel {
            Kernel::Modal(k) => k.eval_add(omega, g, modal),
            Kernel::Hessenberg(k) => k.eval(omega, g, hessenberg),
            Kernel::Dense(k) => k.eval(omega, g),
        };
        if !ok {
            return Err(FrfError::SingularAt { omega });
        }
        self.add_feedthrough(omega, g);
        Ok(())
    }

    fn add_feedthrough(&self, omega: f64, g: &mut [c64]) {
        for ((z, &d), &e) in g.iter_mut().zip(&self.d).zip(&self.e) {
            *z += c64::new(d, omega * e);
        }
    }

    fn feedthrough_norm(&self, omega: f64) -> f64 {
        self.d
            .iter()
            .zip(&self.e)
            .map(|(&d, &e)| d * d + (omega * e) * (omega * e))
            .sum::<f64>()
            .sqrt()
    }
}

/// Below this fraction of the natural scale `‖C‖‖X‖ + ‖D + jωE‖`, a response
/// is compared absolutely rather than relatively (it is a near-cancellation,
/// e.g. a transmission zero or a connected tandem's zero DC gain, where no
/// method has relative accuracy).
const CANCELLATION_FLOOR: f64 = 1e-6;

/// The refinement's error estimate is first order in the residual: it is
/// trusted only where the backward error is at most this.
const FIRST_ORDER_BACKWARD_ERROR: f64 = 1e-8;

/// The outcome of one check frequency.
struct Check {
    backward_error: f64,
    /// `‖C δ‖ / max(‖G‖, floor · scale)`, δ the refinement correction.
    forward_error: f64,
    /// The largest accepted forward error here.
    allowed: f64,
    output_discrepancy: f64,
}

impl Check {
    fn failed() -> Check {
        Check {
            backward_error: f64::INFINITY,
            forward_error: f64::INFINITY,
            allowed: 0.0,
            output_discrepancy: f64::INFINITY,
        }
    }

    /// NaN fails every comparison.
    fn passes(&self, tolerance: f64) -> bool {
        self.backward_error <= FIRST_ORDER_BACKWARD_ERROR
            && self.forward_error <= self.allowed
            && self.output_discrepancy <= tolerance
    }
}

/// `a / b`, 0 for 0 / 0, infinite for a positive `a` over 0.
fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 {
        a / b
    } else if a == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

fn frobenius(x: &[c64]) -> f64 {
    x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt()
}

fn frobenius_diff(a: &[c64], b: &[c64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm_sqr())
        .sum::<f64>()
        .sqrt()
}

/// What a candidate kernel's states at a check frequency are computed from.
enum Basis {
    /// The eigenbasis of the modal kernel.
    Modal(Box<ModalStates>),
    /// The `Q` of the Hessenberg kernel's `A = Q H Qᵀ`.
    Hessenberg(Mat<f64>),
}

/// The frequencies (rad/s) at which a method is checked: with a grid, its two
/// ends, its middle and the grid points nearest to the damped frequencies of
/// the `pole_checks` least damped poles in range; without one, those damped
/// frequencies and the smallest and largest nonzero pole magnitudes.
fn check_frequencies(poles: &[c64], grid: Option<&FrequencyGrid>, pole_checks: usize) -> Vec<f64> {
    let modes = light_modes(poles);
    let mut omegas = match grid {
        Some(g) => {
            let w = g.omega();
            let mut idx = vec![0, w.len() / 2, w.len() - 1];
            idx.extend(
                modes
                    .iter()
                    .filter(|md| md.omega_d >= g.omega_min() && md.omega_d <= g.omega_max())
                    .take(pole_checks)
                    .map(|md| g.nearest_index(md.omega_d)),
            );
            idx.into_iter().map(|k| w[k]).collect::<Vec<f64>>()
        }
        None => {
            let mut w: Vec<f64> = modes
                .iter()
                .take(pole_checks)
                .map(|md| md.omega_d)
                .collect();
            let mags = poles
                .iter()
                .map(|p| p.norm())
                .filter(|&r| r > 0.0 && r.is_finite());
            let (lo, hi) = mags.fold((f64::INFINITY, 0.0_f64), |(lo, hi), r| {
                (lo.min(r), hi.max(r))
            });
            if hi > 0.0 {
                w.extend([lo, hi]);
            } else {
                w.push(1.0);
            }
            w
        }
    };
    omegas.sort_by(f64::total_cmp);
    omegas.dedup();
    omegas
}
