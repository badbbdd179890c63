//! `hps` as a library: the command modules' building functions (the
//! study, tables, linearisation and FRFs, nonlinear runs), the CLI's
//! argument types and its file output. The `hps` binary (`main.rs`) only
//! parses the command line and calls [`Cli::run`]; the Python package
//! (`crates/hps-py`) calls the same building functions, so both front ends
//! produce the same numbers from the same inputs.
//!
//! Only this crate (and the Python front end above it) touches the file
//! system or the terminal; the numerical crates below never do.

pub mod args;
pub mod design;
pub mod fit_cmd;
pub mod frf_cmd;
pub mod io;
pub mod linearise_cmd;
pub mod optimise_cmd;
pub mod out;
pub mod progress;
pub mod report_beyond;
pub mod report_calibration;
pub mod report_cmd;
pub mod report_full;
pub mod report_summary;
pub mod simulate_cmd;
pub mod ss_file;
pub mod tables_cmd;

use clap::{Parser, Subcommand};

/// Analysis and design of interconnected hydro-pneumatic truck suspensions.
#[derive(Parser)]
#[command(name = "hps", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Static equilibrium, linear state space (A, B, C, D) and modal table.
    Linearise(linearise_cmd::Args),
    /// Frequency responses G11…G33 of several designs: SVGs and CSV.
    Frf(frf_cmd::Args),
    /// Conductor sizing on clarabel: weighted optimum, Pareto front, semi-active schedule.
    Optimise(optimise_cmd::Args),
    /// The whole study as a folder with index.html, SVGs, CSVs and study.json.
    Report(report_cmd::Args),
    /// The paper's Table 2: peak tyre forces over the 5 km/h bump.
    Table2(tables_cmd::Table2Args),
    /// The paper's Table 3: tandem DLSC on random roads, spectral and time domain.
    Table3(tables_cmd::Table3Args),
    /// Nonlinear time-domain run over a speed bump or a random road.
    #[command(subcommand)]
    Simulate(simulate_cmd::Which),
    /// Calibrate vehicle-file fields to targets (bump peaks, DLSC, FRFs, histories, modes).
    Fit(fit_cmd::Args),
}

impl Cli {
    /// Runs the parsed command: computes, writes its files as a set and
    /// prints its summary on stdout.
    pub fn run(self) -> anyhow::Result<()> {
        match self.command {
            Command::Linearise(a) => linearise_cmd::run(a),
            Command::Simulate(w) => simulate_cmd::run(w),
            Command::Frf(a) => frf_cmd::run(a),
            Command::Table2(a) => tables_cmd::run2(a),
            Command::Report(a) => report_cmd::run(a),
            Command::Optimise(a) => optimise_cmd::run(a),
            Command::Table3(a) => tables_cmd::run3(a),
            Command::Fit(a) => fit_cmd::run(a),
        }
    }
}
