//! `granseg theory <quantity>`: the kinetic theory's predictions on the command line.
//!
//! Every quantity is a subcommand; its parameters are flags that take a single
//! value, a list (`1,2,4`) or a range (`a:b:n` linear, `a:b:log:n` geometric;
//! see [`crate::cli::format`]). The Cartesian product of all lists is evaluated
//! (`mu` varies fastest) and printed as an aligned table, CSV (`--format csv`)
//! or JSON (`--format json`: an array with one object per parameter point,
//! holding the inputs under their flag names and the results under the column
//! names listed in `granseg theory <quantity> --help`).
//!
//! Reduced units: `m = sigma = 1`; rates in units of `nu = p/eta0`, transport
//! coefficients relative to their elastic first-Sonine values (`eta0`,
//! `lambda0`). Bad input exits with code 2 and a message naming the parameter,
//! the value and the valid range. A theory failure at one point (for example
//! no physical root) leaves that result empty (`-` in tables, empty in CSV,
//! `null` in JSON) and prints a warning on stderr.

mod backend;
mod paper;
mod params;
mod quantities;

use crate::cli::format::OutputFormat;
use clap::{Subcommand, ValueEnum};
use params::{GasFlags, ImpurityFlags};

const THEORY_ABOUT: &str = "\
Theoretical predictions of the kinetic theory (dilute gas, Boltzmann; reduced units m = sigma = 1,
rates in units of nu = p/eta0). Without a quantity, `paper` is run.";

const THEORY_AFTER: &str = "\
PARAMETERS: every numeric flag takes a value (0.9, 1/8), a list (1,2,4), a linear range a:b:n
or a geometric range a:b:log:n (e.g. --mu 0.125:8:log:7 gives 1/8,1/4,...,8); the Cartesian
product of all lists is evaluated. Without --alpha0, alpha0 = alpha at every point.

EXAMPLES:
  granseg theory paper
  granseg theory chi --case II --dim 3 --alpha 0.9 --alpha0 0.9 --omega 1 --mu 0.125:8:log:25
  granseg theory lambda --case II --alpha 0.5:1:6 --format csv
  granseg theory lambda-factor --sonine all --case I --mu 1/8,1/2,2,8 --format json
  granseg theory marginal --alpha 0.8 --omega 0.5:2:16 --sonine second
  granseg theory marginal --alpha 0.8 --phi 0.1 --omega 0.25:4:log:9   (Fig. 4, Enskog)";

/// Arguments of `granseg theory`.
#[derive(clap::Args)]
#[command(about = THEORY_ABOUT, after_help = THEORY_AFTER)]
pub struct Args {
    /// The quantity to compute (default: `paper`).
    #[command(subcommand)]
    quantity: Option<Quantity>,
    /// Output format: aligned table, CSV with a header line, or a JSON array of records.
    #[arg(long, value_enum, default_value_t = OutputFormat::Table, global = true)]
    format: OutputFormat,
}

/// Reference state of the gas for the cumulant, the cooling rate and NS coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StateArg {
    /// Steady state heated by a white-noise (stochastic) thermostat (Case I).
    WhiteNoise,
    /// Homogeneous cooling state (free cooling).
    Hcs,
}

/// Which temperature ratio (and drive) a quantity is evaluated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CaseArg {
    /// Case I: white-noise thermostat, chi_I from chi zeta0 = mu zeta (NS).
    #[value(name = "I", alias = "i", alias = "1")]
    I,
    /// Case II: sheared gas (uniform heat flux), chi_II from Grad's method.
    #[value(name = "II", alias = "ii", alias = "2")]
    II,
    /// Homogeneous cooling state: chi_HCS from zeta0 = zeta.
    #[value(name = "hcs", alias = "HCS")]
    Hcs,
    /// All of the above, one column each.
    #[value(name = "all")]
    All,
}

/// Sonine level of the tracer diffusion coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SonineArg {
    /// Standard first Sonine approximation.
    First,
    /// Modified first Sonine approximation (expansion around the reference distribution).
    Modified,
    /// Second Sonine approximation.
    Second,
    /// All three, one column each.
    All,
}

/// The quantities of `granseg theory` (the first doc line is the summary shown by
/// `granseg theory --help`, the rest documents the output columns).
#[derive(Subcommand)]
enum Quantity {
    /// The paper's dilute predictions: chi, Lambda (3 Sonine levels) vs mu; lambda* vs alpha
    ///
    /// Table 1: Case I (chi_I) and Case II (chi_II) temperature ratios and the thermal
    /// diffusion factor at standard first, modified first and second Sonine order, for
    /// d = 3, alpha = alpha0 = 0.9, omega = 1, mu in {1/8, ..., 8}. Table 2: reduced thermal
    /// conductivity lambda* (NS Case I, Grad Case II) for alpha in {0.5, ..., 1}.
    /// JSON: an object with the arrays "temperature_ratio_and_thermal_diffusion" (columns d,
    /// alpha, alpha0, mu, omega, case, chi, Lambda_first, Lambda_modified, Lambda_second) and
    /// "thermal_conductivity" (d, alpha, lambda_star_I, lambda_star_I_maxwell,
    /// lambda_star_II, a_star).
    Paper(paper::PaperArgs),
    /// Cooling rate of the gas zeta* = zeta/nu
    ///
    /// zeta* = (d+2)(1-alpha^2)/(4d) (1 + 3 a2/16). Columns: state, a2, zeta_star (with a2),
    /// zeta_star_maxwell (a2 = 0).
    Zeta(StateFlags),
    /// Fourth cumulant a2 of the gas (first Sonine; white-noise heated state or HCS)
    ///
    /// Columns: state, a2.
    A2(StateFlags),
    /// NS shear viscosity eta* = eta/eta0 of the gas (first Sonine)
    ///
    /// Columns: state, a2, eta_star (with a2), eta_star_maxwell (a2 = 0).
    Eta(StateFlags),
    /// Thermal conductivity lambda* = lambda/lambda0: NS Case I and/or Grad Case II
    ///
    /// Case I: NS, white-noise heated gas (local balance). Case II: Grad's 13 moments in the
    /// sheared gas with uniform heat flux. Columns: lambda_star_I, lambda_star_I_maxwell
    /// (a2 = 0), lambda_star_II.
    Lambda(GasCaseFlags),
    /// Density coefficient of the heat flux mu* = n mu/(T lambda0) (NS, first Sonine)
    ///
    /// q = -lambda grad T - mu grad n. Columns: state, a2, mu_star (with a2), mu_star_maxwell
    /// (a2 = 0).
    #[command(name = "mu-coefficient")]
    MuCoefficient(StateFlags),
    /// Steady simple shear flow (Grad): shear rate a*, pressure tensor P_ij/p, eta*
    ///
    /// Columns: a_star = a/nu, Pxx, Pyy, Pzz (empty for disks), Pxy (reduced with p = nT),
    /// eta_star = -Pxy/a_star, zeta_star.
    Shear(GasOnlyFlags),
    /// Cooling rate of the impurity zeta0* = zeta0/nu at a given chi = T0/T
    ///
    /// White-noise heated gas. Columns: chi, a0 (impurity cumulant at chi), zeta0_star (with
    /// a2 and a0), zeta0_star_maxwell (Maxwellian impurity and gas).
    Zeta0(Zeta0Flags),
    /// Temperature ratio chi = T0/T: Case I, Case II (Grad), HCS
    ///
    /// Columns: chi_I (chi zeta0 = mu zeta, cumulants kept), chi_II (Grad, impurity in
    /// simple shear), chi_HCS (zeta0 = zeta, Maxwellian).
    Chi(ChiFlags),
    /// The three NS tracer diffusion coefficients D0*, Dp*, DT*
    ///
    /// j0 = -m0 n0 (D0 grad ln x0 + Dp grad ln p + DT grad ln T), x0 = n0/n, reduced
    /// D* = m nu D/T, white-noise heated dilute gas, with chi of --case (or --chi).
    /// Columns: case, chi, D0_star_<level>, Dp_star_<level>, DT_star_<level> for
    /// level = first, modified, second.
    Diffusion(DiffusionFlags),
    /// Thermal diffusion factor Lambda (bulk; > 0: impurity to the cold wall)
    ///
    /// Lambda = -(d ln(n0/n)/dy)/(d ln T/dy) = DT*/D0* at zero impurity flux and uniform
    /// pressure, with chi of --case (or --chi). Columns: case, chi, Lambda_first,
    /// Lambda_modified, Lambda_second.
    #[command(name = "lambda-factor", alias = "thermal-diffusion")]
    LambdaFactor(DiffusionFlags),
    /// Marginal segregation curve Lambda = 0: omega list -> mu
    ///
    /// For each omega of --omega, the mass ratios mu in [1/20, 20] where Lambda changes sign
    /// (chi of --case). One row per root: columns case, sonine, omega, root (index), mu (empty
    /// when there is no sign change).
    Marginal(MarginalFlags),
}

/// Gas flags plus the reference state.
#[derive(clap::Args, Debug, Clone)]
pub struct StateFlags {
    /// Gas parameters.
    #[command(flatten)]
    pub gas: GasFlags,
    /// Reference state of the gas.
    #[arg(long, value_enum, default_value_t = StateArg::WhiteNoise)]
    pub state: StateArg,
}

/// Gas flags only.
#[derive(clap::Args, Debug, Clone)]
pub struct GasOnlyFlags {
    /// Gas parameters.
    #[command(flatten)]
    pub gas: GasFlags,
}

/// Gas flags plus a case (I: NS white noise; II: Grad sheared; all).
#[derive(clap::Args, Debug, Clone)]
pub struct GasCaseFlags {
    /// Gas parameters.
    #[command(flatten)]
    pub gas: GasFlags,
    /// I: NS white-noise heated gas; II: Grad's sheared gas with uniform heat flux; all: both.
    #[arg(long, value_enum, default_value_t = CaseArg::All)]
    pub case: CaseArg,
}

/// Impurity flags plus a temperature ratio.
#[derive(clap::Args, Debug, Clone)]
pub struct Zeta0Flags {
    /// Mechanical parameters.
    #[command(flatten)]
    pub imp: ImpurityFlags,
    /// Temperature ratio chi = T0/T > 0 (list or range).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "1",
        allow_hyphen_values = true
    )]
    pub chi: String,
}

/// Impurity flags plus a case.
#[derive(clap::Args, Debug, Clone)]
pub struct ChiFlags {
    /// Mechanical parameters.
    #[command(flatten)]
    pub imp: ImpurityFlags,
    /// Which temperature ratio: I, II, hcs or all.
    #[arg(long, value_enum, default_value_t = CaseArg::All)]
    pub case: CaseArg,
    /// Solid volume fraction phi: 0 = dilute (Boltzmann); phi > 0 = Enskog, Case I only
    /// (list or range).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "0",
        allow_hyphen_values = true
    )]
    pub phi: String,
}

/// Impurity flags plus case, Sonine level and an optional chi override.
#[derive(clap::Args, Debug, Clone)]
pub struct DiffusionFlags {
    /// Mechanical parameters.
    #[command(flatten)]
    pub imp: ImpurityFlags,
    /// Temperature ratio used: chi_I (I), chi_II (II) or chi_HCS (hcs); `all` = I and II.
    #[arg(long, value_enum, default_value_t = CaseArg::I)]
    pub case: CaseArg,
    /// Sonine level of the diffusion coefficients.
    #[arg(long, value_enum, default_value_t = SonineArg::All)]
    pub sonine: SonineArg,
    /// Galerkin Sonine orders N (integers 1 to 10, e.g. `4` or `1,2,4,6`) instead of the
    /// --sonine levels: the NS solution on the Sonine polynomials up to order N, collision
    /// elements by exact Gauss cubature (N = 1 equals `first`, N = 2 `second`); dilute gas,
    /// and Enskog (phi > 0) for spheres. Columns end in _N1, _N2, ... Cost per value: dilute
    /// ~12 ms at N = 4, ~0.1 s at N = 6; Enskog ~0.1 s at N = 2, ~1 s at N = 6.
    #[arg(long, value_name = "LIST", conflicts_with = "sonine")]
    pub order: Option<String>,
    /// Use these temperature ratios chi = T0/T instead of the case's (list or range;
    /// dilute only).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub chi: Option<String>,
    /// Solid volume fraction phi: 0 = dilute (Boltzmann); phi > 0 = Enskog, Case I only
    /// (list or range).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "0",
        allow_hyphen_values = true
    )]
    pub phi: String,
}

/// Flags of the marginal curve.
#[derive(clap::Args, Debug, Clone)]
pub struct MarginalFlags {
    /// Gas parameters.
    #[command(flatten)]
    pub gas: GasFlags,
    /// Impurity-gas restitution alpha0 in (0, 1] [default: equal to alpha].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub alpha0: Option<String>,
    /// Diameter ratios omega = sigma0/sigma at which the curve is evaluated.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "0.2:5:log:25",
        allow_hyphen_values = true
    )]
    pub omega: String,
    /// Temperature ratio used along the curve: I (chi_I) or II (chi_II).
    #[arg(long, value_enum, default_value_t = CaseArg::I)]
    pub case: CaseArg,
    /// Sonine level of the curve.
    #[arg(long, value_enum, default_value_t = SonineArg::All)]
    pub sonine: SonineArg,
    /// Galerkin Sonine orders N (integers 1 to 10, e.g. `4` or `1,2,4,6`) instead of the
    /// --sonine levels: the NS solution on the Sonine polynomials up to order N, collision
    /// elements by exact Gauss cubature (N = 1 equals `first`, N = 2 `second`); dilute gas,
    /// and Enskog (phi > 0) for spheres. Columns end in _N1, _N2, ... Cost per value: dilute
    /// ~12 ms at N = 4, ~0.1 s at N = 6; Enskog ~0.1 s at N = 2, ~1 s at N = 6.
    #[arg(long, value_name = "LIST", conflicts_with = "sonine")]
    pub order: Option<String>,
    /// Solid volume fraction phi: 0 = dilute (Boltzmann); phi > 0 = Enskog, Case I only
    /// (list or range).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "0",
        allow_hyphen_values = true
    )]
    pub phi: String,
}

/// Run `granseg theory`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let format = args.format;
    let quantity = args
        .quantity
        .unwrap_or_else(|| Quantity::Paper(paper::PaperArgs::default()));
    let out = match quantity {
        Quantity::Paper(a) => return paper::run(&a, format),
        Quantity::Zeta(a) => quantities::zeta(&a)?,
        Quantity::A2(a) => quantities::a2(&a)?,
        Quantity::Eta(a) => quantities::eta(&a)?,
        Quantity::Lambda(a) => quantities::lambda(&a)?,
        Quantity::MuCoefficient(a) => quantities::mu_coefficient(&a)?,
        Quantity::Shear(a) => quantities::shear(&a)?,
        Quantity::Zeta0(a) => quantities::zeta0(&a)?,
        Quantity::Chi(a) => quantities::chi(&a)?,
        Quantity::Diffusion(a) => quantities::diffusion(&a)?,
        Quantity::LambdaFactor(a) => quantities::lambda_factor(&a)?,
        Quantity::Marginal(a) => quantities::marginal(&a)?,
    };
    quantities::flush_warnings();
    print!("{}", out.render(format));
    Ok(())
}
