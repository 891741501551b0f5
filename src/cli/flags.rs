//! Command-line flags that set the library's parameters: the parsers of its named values
//! ([`Choice`]) and the flags of a shear run.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use mikado::choice::Choice;
use mikado::minimize::Solver;
use mikado::shear::{Predictor, ShearParams};

/// The parser of a named value: its names (with their help) and nothing else.
pub fn choice<T: Choice + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(
        T::ALL
            .iter()
            .map(|v| PossibleValue::new(v.name()).help(v.help())),
    )
    .map(|s: String| T::from_name(&s).expect("one of the possible values"))
}

fn defaults() -> ShearParams {
    ShearParams::default()
}

/// The parameters of one shear run (`ShearParams`, whose defaults these are).
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct ShearFlags {
    /// Bending stiffness kappa (paper Eq. 2), in units of mu times length squared.
    #[arg(allow_hyphen_values = true, long)]
    kappa: f64,
    /// Stretching stiffness mu (paper Eq. 1).
    #[arg(allow_hyphen_values = true, long, default_value_t = defaults().mu)]
    mu: f64,
    /// The first (smallest) strain of the schedule. With the defaults of --gamma-max and
    /// --steps: the paper's 40 strains from 1e-3, to gamma = 2. The profiles of pipeline.toml
    /// run their own grid (the paper profile 64 strains from 1e-5 to 2, in linear response
    /// for every kappa at its first strain; at 1e-3 soft networks are already beyond it).
    #[arg(allow_hyphen_values = true, long, default_value_t = defaults().gamma_min)]
    gamma_min: f64,
    /// The last (largest) strain of the schedule.
    #[arg(allow_hyphen_values = true, long, default_value_t = defaults().gamma_max)]
    gamma_max: f64,
    /// Number of strains, log-spaced from gamma-min to gamma-max, both included.
    #[arg(long, default_value_t = defaults().steps)]
    steps: usize,
    /// The minimizer of each strain step.
    #[arg(long, value_parser = choice::<Solver>(), default_value = defaults().solver.as_str())]
    solver: Solver,
    /// Relative residual tolerance: the largest gradient component beyond its round-off
    /// floor, over the mean force on a plate node.
    #[arg(allow_hyphen_values = true, long, default_value_t = defaults().ftol)]
    ftol: f64,
    /// Shear towards -x.
    #[arg(long)]
    negative: bool,
    /// Halvings of the increment allowed per step before a step is written as failed.
    #[arg(long, default_value_t = defaults().max_halvings)]
    max_halvings: u32,
    /// Cap on one minimization, in seconds (0: none).
    #[arg(allow_hyphen_values = true, long, default_value_t = defaults().step_time_limit)]
    step_time_limit: f64,
    /// Iteration cap on one minimization (0: 500 for Newton, 1,000,000 for the others). A
    /// cap, unlike a time limit, gives the same result on every machine.
    #[arg(long, default_value_t = defaults().max_iter)]
    max_iter: u64,
    /// Initial guess of each step.
    #[arg(long, value_parser = choice::<Predictor>(), default_value = defaults().predictor.name())]
    predictor: Predictor,
    /// Run only the first N strains of the schedule (the grid stays that of --steps, so a
    /// shorter window is the beginning of a longer one: the pipeline continues it; --resume
    /// needs the same --window). Default: all.
    #[arg(long, value_name = "N")]
    window: Option<usize>,
}

impl ShearFlags {
    pub fn params(&self) -> ShearParams {
        ShearParams {
            kappa: self.kappa,
            mu: self.mu,
            gamma_min: self.gamma_min,
            gamma_max: self.gamma_max,
            steps: self.steps,
            solver: self.solver,
            ftol: self.ftol,
            negative: self.negative,
            max_halvings: self.max_halvings,
            step_time_limit: self.step_time_limit,
            max_iter: self.max_iter,
            predictor: self.predictor,
            window: self.window,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        flags: ShearFlags,
    }

    #[test]
    fn the_flags_default_to_the_librarys_parameters_and_set_every_field() {
        let d = Cli::parse_from(["x", "--kappa", "1e-5"]).flags.params();
        assert_eq!(d, ShearParams::default());
        let all = Cli::parse_from([
            "x",
            "--kappa",
            "2e-4",
            "--mu",
            "2",
            "--gamma-min",
            "1e-4",
            "--gamma-max",
            "0.5",
            "--steps",
            "7",
            "--solver",
            "cg",
            "--ftol",
            "1e-6",
            "--negative",
            "--max-halvings",
            "2",
            "--step-time-limit",
            "3",
            "--max-iter",
            "9",
            "--predictor",
            "tangent",
            "--window",
            "5",
        ])
        .flags
        .params();
        let expected = ShearParams {
            kappa: 2e-4,
            mu: 2.0,
            gamma_min: 1e-4,
            gamma_max: 0.5,
            steps: 7,
            solver: Solver::Cg,
            ftol: 1e-6,
            negative: true,
            max_halvings: 2,
            step_time_limit: 3.0,
            max_iter: 9,
            predictor: Predictor::Tangent,
            window: Some(5),
        };
        assert_eq!(all, expected);
        assert!(Cli::try_parse_from(["x", "--kappa", "1", "--solver", "magic"]).is_err());
    }
}

/// A number as a message shows it: as typed where that is short (5, 0.01), in exponent form
/// where plain digits would run long (1e300 is not 301 digits).
pub(crate) fn shown(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
