//! Table builders of the single-quantity subcommands of `granseg theory`.

use super::backend;
use super::backend::{ChiSource, Level};
use super::params::{
    GasPoint, ImpurityFlags, chi_list, dims_of, mechanics_columns, mechanics_values, phi_list,
};
use super::{
    CaseArg, ChiFlags, DiffusionFlags, GasCaseFlags, GasOnlyFlags, MarginalFlags, SonineArg,
    StateArg, StateFlags, Zeta0Flags,
};
use crate::cli::format::{Domain, Table, Value, check_product_size, parse_list};
use crate::input_error;
use granseg_core::Mechanics;
use granseg_theory::gas::cooling::{self, ReferenceState};
use granseg_theory::gas::transport::{CumulantCorrection, NsTransport, ns_transport};

/// The theory's reference state for a `--state` flag.
fn state(s: StateArg) -> ReferenceState {
    match s {
        StateArg::WhiteNoise => ReferenceState::WhiteNoise,
        StateArg::Hcs => ReferenceState::Hcs,
    }
}

fn state_name(s: StateArg) -> &'static str {
    match s {
        StateArg::WhiteNoise => "white_noise",
        StateArg::Hcs => "hcs",
    }
}

/// Warnings collected while a table is built, keyed by their message, with the first
/// parameter point and the number of points where they occurred.
static WARNINGS: std::sync::Mutex<Vec<(String, String, usize)>> = std::sync::Mutex::new(Vec::new());

/// Record a warning about `what` at the point `at` (printed once per message by
/// [`flush_warnings`]).
pub(super) fn warn(what: &str, err: &dyn std::fmt::Display, at: &dyn std::fmt::Display) {
    let msg = format!("{what}: {err}");
    if let Ok(mut w) = WARNINGS.lock() {
        if let Some(entry) = w.iter_mut().find(|(m, _, _)| *m == msg) {
            entry.2 += 1;
        } else {
            w.push((msg, at.to_string(), 1));
        }
    }
}

/// Print the collected warnings on stderr, one line per distinct message.
pub(super) fn flush_warnings() {
    if let Ok(mut w) = WARNINGS.lock() {
        for (msg, at, n) in w.drain(..) {
            if n > 1 {
                eprintln!("warning: {msg} (at {at} and {} more points)", n - 1);
            } else {
                eprintln!("warning: {msg} (at {at})");
            }
        }
    }
}

/// A theory result as a table cell: the number, or empty with a warning.
pub(super) fn cell<E: std::fmt::Display>(
    r: Result<f64, E>,
    what: &str,
    at: &dyn std::fmt::Display,
) -> Value {
    match r {
        Ok(x) => Value::Num(x),
        Err(e) => {
            warn(what, &e, at);
            Value::Missing
        }
    }
}

/// Display helper of a gas point for warnings.
struct GasAt<'a>(&'a GasPoint);

impl std::fmt::Display for GasAt<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "d = {}, alpha = {}", self.0.d, self.0.alpha)
    }
}

fn gas_table(
    title: &str,
    flags: &crate::cli::theory::params::GasFlags,
    extra_inputs: &[&str],
    results: &[&str],
) -> anyhow::Result<(Table, Vec<GasPoint>)> {
    let points = flags.points().map_err(input_error)?;
    let mut cols = GasPoint::columns();
    cols.extend(extra_inputs.iter().map(|s| s.to_string()));
    let n_inputs = cols.len();
    cols.extend(results.iter().map(|s| s.to_string()));
    Ok((
        Table::new(cols).with_title(title).with_inputs(n_inputs),
        points,
    ))
}

/// `granseg theory zeta`.
pub fn zeta(a: &StateFlags) -> anyhow::Result<Table> {
    let (mut t, points) = gas_table(
        "Reduced cooling rate zeta* = zeta/nu of the gas (first Sonine)",
        &a.gas,
        &["state"],
        &["a2", "zeta_star", "zeta_star_maxwell"],
    )?;
    for p in points {
        let a2 = cooling::a2(p.d, p.alpha, state(a.state));
        let mut row = p.values();
        row.push(state_name(a.state).into());
        row.push(a2.into());
        row.push(cooling::cooling_rate(p.d, p.alpha, a2).into());
        row.push(cooling::cooling_rate(p.d, p.alpha, 0.0).into());
        t.push(row);
    }
    t.note("zeta_star uses a2 of the state; zeta_star_maxwell sets a2 = 0.");
    Ok(t)
}

/// `granseg theory a2`.
pub fn a2(a: &StateFlags) -> anyhow::Result<Table> {
    let (mut t, points) = gas_table(
        "Fourth cumulant a2 of the gas (first Sonine)",
        &a.gas,
        &["state"],
        &["a2"],
    )?;
    for p in points {
        let mut row = p.values();
        row.push(state_name(a.state).into());
        row.push(cooling::a2(p.d, p.alpha, state(a.state)).into());
        t.push(row);
    }
    Ok(t)
}

/// NS coefficients with and without the cumulant.
fn ns_pair(
    p: &GasPoint,
    st: ReferenceState,
) -> Result<(NsTransport, NsTransport), granseg_theory::TheoryError> {
    Ok((
        ns_transport(p.d, p.alpha, st, CumulantCorrection::FirstSonine)?,
        ns_transport(p.d, p.alpha, st, CumulantCorrection::Maxwellian)?,
    ))
}

/// Shared body of `eta` and `mu-coefficient`: one NS coefficient with and without a2.
fn ns_quantity(
    a: &StateFlags,
    title: &str,
    name: &str,
    pick: fn(&NsTransport) -> f64,
) -> anyhow::Result<Table> {
    let maxwell = format!("{name}_maxwell");
    let (mut t, points) = gas_table(title, &a.gas, &["state"], &["a2", name, &maxwell])?;
    for p in points {
        let mut row = p.values();
        row.push(state_name(a.state).into());
        match ns_pair(&p, state(a.state)) {
            Ok((with, without)) => {
                row.push(with.a2.into());
                row.push(pick(&with).into());
                row.push(pick(&without).into());
            }
            Err(e) => {
                warn(name, &e, &GasAt(&p));
                row.extend([Value::Missing, Value::Missing, Value::Missing]);
            }
        }
        t.push(row);
    }
    t.note(format!(
        "{name} keeps the cumulant a2 of the state (linearly); {maxwell} sets a2 = 0."
    ));
    Ok(t)
}

/// `granseg theory eta`.
pub fn eta(a: &StateFlags) -> anyhow::Result<Table> {
    ns_quantity(
        a,
        "Reduced NS shear viscosity eta* = eta/eta0 (first Sonine)",
        "eta_star",
        |c| c.eta,
    )
}

/// `granseg theory mu-coefficient`.
pub fn mu_coefficient(a: &StateFlags) -> anyhow::Result<Table> {
    ns_quantity(
        a,
        "Reduced density coefficient of the heat flux mu* = n mu/(T lambda0) (NS, first Sonine)",
        "mu_star",
        |c| c.mu,
    )
}

/// `granseg theory lambda`.
pub fn lambda(a: &GasCaseFlags) -> anyhow::Result<Table> {
    let case_i = matches!(a.case, CaseArg::I | CaseArg::All);
    let case_ii = matches!(a.case, CaseArg::II | CaseArg::All);
    if a.case == CaseArg::Hcs {
        return Err(input_error(
            "invalid --case hcs for lambda: must be I (NS, white-noise heated gas), \
             II (Grad, sheared gas) or all; the HCS conductivity is not a quantity of the paper",
        ));
    }
    let mut results = Vec::new();
    if case_i {
        results.extend(["lambda_star_I", "lambda_star_I_maxwell"]);
    }
    if case_ii {
        results.push("lambda_star_II");
    }
    let (mut t, points) = gas_table(
        "Reduced thermal conductivity lambda* = lambda/lambda0",
        &a.gas,
        &[],
        &results,
    )?;
    for p in points {
        let mut row = p.values();
        if case_i {
            match ns_pair(&p, ReferenceState::WhiteNoise) {
                Ok((with, without)) => row.extend([with.lambda.into(), without.lambda.into()]),
                Err(e) => {
                    warn("lambda_star_I", &e, &GasAt(&p));
                    row.extend([Value::Missing, Value::Missing]);
                }
            }
        }
        if case_ii {
            row.push(cell(
                backend::grad_thermal_conductivity(p.d, p.alpha),
                "lambda_star_II",
                &GasAt(&p),
            ));
        }
        t.push(row);
    }
    if case_i {
        t.note(
            "lambda_star_I: NS, white-noise heated gas, first Sonine with a2 (maxwell: a2 = 0).",
        );
    }
    if case_ii {
        t.note("lambda_star_II: Grad's 13 moments, sheared gas with uniform heat flux (Case II).");
    }
    Ok(t)
}

/// Display helper of an impurity point for warnings.
struct MechAt<'a>(&'a Mechanics);

impl std::fmt::Display for MechAt<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let m = self.0;
        write!(
            f,
            "d = {}, alpha = {}, alpha0 = {}, mu = {}, omega = {}",
            m.d, m.alpha, m.impurity.alpha0, m.impurity.mu, m.impurity.omega
        )
    }
}

/// The Sonine levels of a `--sonine` flag.
/// `--order` with `--phi > 0` for disks is an input error: the arbitrary-order Enskog solution
/// is written for spheres (`diffusion::enskog::sonine_order`).
fn no_order_with_phi_for_disks(
    order: &Option<String>,
    phis: &[f64],
    dims: &[granseg_core::Dimension],
) -> anyhow::Result<()> {
    let disks = dims.contains(&granseg_core::Dimension::Two);
    if let (Some(o), true, true) = (order, phis.iter().any(|&p| p > 0.0), disks) {
        return Err(input_error(format!(
            "invalid --order {o} with --phi > 0 and d = 2: the arbitrary-order Enskog solution \
             is implemented for spheres (d = 3); disks at phi > 0 have the levels first, \
             modified and second (--sonine)"
        )));
    }
    Ok(())
}

fn levels(s: SonineArg, order: &Option<String>) -> anyhow::Result<Vec<Level>> {
    if let Some(spec) = order {
        let max = granseg_theory::diffusion::sonine_order::MAX_ORDER;
        let bad = || {
            input_error(format!(
                "invalid --order {spec}: must be a list of integers from 1 to {max} (Sonine \
                 orders N, e.g. 4 or 1,2,4,6)"
            ))
        };
        let mut out = Vec::new();
        for item in spec.split(',') {
            let n: usize = item.trim().parse().map_err(|_| bad())?;
            if !(1..=max).contains(&n) {
                return Err(bad());
            }
            if !out.contains(&Level::Order(n)) {
                out.push(Level::Order(n));
            }
        }
        return Ok(out);
    }
    Ok(match s {
        SonineArg::First => vec![Level::First],
        SonineArg::Modified => vec![Level::Modified],
        SonineArg::Second => vec![Level::Second],
        SonineArg::All => vec![Level::First, Level::Modified, Level::Second],
    })
}

/// The temperature-ratio sources of a `--case` flag.
fn sources(c: CaseArg) -> Vec<ChiSource> {
    match c {
        CaseArg::I => vec![ChiSource::I],
        CaseArg::II => vec![ChiSource::II],
        CaseArg::Hcs => vec![ChiSource::Hcs],
        CaseArg::All => vec![ChiSource::I, ChiSource::II, ChiSource::Hcs],
    }
}

fn chi_column(s: ChiSource) -> &'static str {
    match s {
        ChiSource::I => "chi_I",
        ChiSource::II => "chi_II",
        ChiSource::Hcs => "chi_HCS",
    }
}

/// `granseg theory shear`.
pub fn shear(a: &GasOnlyFlags) -> anyhow::Result<Table> {
    let (mut t, points) = gas_table(
        "Steady simple shear flow of the gas (Grad's method)",
        &a.gas,
        &[],
        &[
            "a_star",
            "Pxx",
            "Pyy",
            "Pzz",
            "Pxy",
            "eta_star",
            "zeta_star",
        ],
    )?;
    for p in points {
        let mut row = p.values();
        match backend::shear(p.d, p.alpha) {
            Ok(s) => {
                row.push(s.a_star.into());
                row.extend(s.p.iter().map(|&x| Value::from(x)));
                row.push(s.eta_star.into());
                row.push(s.zeta_star.into());
            }
            Err(e) => {
                warn("shear", &e, &GasAt(&p));
                row.extend(std::iter::repeat_n(Value::Missing, 7));
            }
        }
        t.push(row);
    }
    t.note("a_star = a/nu; P_ij reduced with p; eta_star = -Pxy/a_star; Pzz empty for disks.");
    Ok(t)
}

fn mech_table(
    title: &str,
    flags: &ImpurityFlags,
    n_extra_inputs: usize,
    extra: &[&str],
) -> anyhow::Result<(Table, Vec<Mechanics>)> {
    let points = flags.points().map_err(input_error)?;
    let mut cols = mechanics_columns();
    let n_inputs = cols.len() + n_extra_inputs;
    cols.extend(extra.iter().map(|s| s.to_string()));
    Ok((
        Table::new(cols).with_title(title).with_inputs(n_inputs),
        points,
    ))
}

/// `granseg theory zeta0`.
pub fn zeta0(a: &Zeta0Flags) -> anyhow::Result<Table> {
    let chis = parse_list("chi", &a.chi, Domain::Positive).map_err(input_error)?;
    let (mut t, points) = mech_table(
        "Reduced impurity cooling rate zeta0* = zeta0/nu (white-noise heated gas)",
        &a.imp,
        1,
        &["chi", "a0", "zeta0_star", "zeta0_star_maxwell"],
    )?;
    check_product_size(&[points.len(), chis.len()]).map_err(input_error)?;
    for m in &points {
        for &chi in &chis {
            let mut row = mechanics_values(m);
            row.push(chi.into());
            match backend::zeta0(m, chi) {
                Ok(v) => row.extend(v.iter().map(|&x| Value::Num(x))),
                Err(e) => {
                    warn("zeta0_star", &e, &MechAt(m));
                    row.extend([Value::Missing, Value::Missing, Value::Missing]);
                }
            }
            t.push(row);
        }
    }
    t.note(
        "a0: impurity fourth cumulant at chi; zeta0_star keeps a2 and a0 (first Sonine); \
         zeta0_star_maxwell: Maxwellian impurity and gas.",
    );
    Ok(t)
}

/// `granseg theory chi`.
pub fn chi(a: &ChiFlags) -> anyhow::Result<Table> {
    let srcs = sources(a.case);
    let mut cols = vec!["phi"];
    cols.extend(srcs.iter().map(|&s| chi_column(s)));
    let (mut t, points) = mech_table("Temperature ratio chi = T0/T", &a.imp, 1, &cols)?;
    let phis = phi_list(&a.phi, &dims_of(&points)).map_err(input_error)?;
    check_product_size(&[points.len(), phis.len()]).map_err(input_error)?;
    for m in &points {
        for &phi in &phis {
            let mut row = mechanics_values(m);
            row.push(phi.into());
            for &s in &srcs {
                row.push(cell(backend::chi_at(m, s, phi), chi_column(s), &MechAt(m)));
            }
            t.push(row);
        }
    }
    t.note(
        "chi_I: chi zeta0 = mu zeta (white noise, NS; Enskog for phi > 0); chi_II: Grad, \
         sheared gas; chi_HCS: zeta0 = zeta (free cooling); chi_II and chi_HCS dilute only.",
    );
    Ok(t)
}

/// One evaluation of the tracer diffusion at a point: `(case, chi, per level
/// [D0*, Dp*, DT*, Lambda] or the error)`.
type DiffusionRow = (&'static str, Option<f64>, Vec<backend::R<[f64; 4]>>);

/// The tracer diffusion rows of one `(mechanics, phi)`: one per case of `--case` (or per
/// given chi), each with every requested level.
fn diffusion_rows(
    m: &Mechanics,
    phi: f64,
    a: &DiffusionFlags,
    given: &Option<Vec<f64>>,
    lv: &[Level],
) -> Vec<DiffusionRow> {
    let with_chi = |chi: f64| -> Vec<backend::R<[f64; 4]>> {
        lv.iter()
            .map(|&l| {
                backend::diffusion(m, chi, l).and_then(|[d0, dp, dt]| {
                    backend::thermal_diffusion_factor(m, chi, l).map(|lam| [d0, dp, dt, lam])
                })
            })
            .collect()
    };
    if let Some(list) = given {
        return list
            .iter()
            .map(|&c| ("given", Some(c), with_chi(c)))
            .collect();
    }
    sources(a.case)
        .into_iter()
        .map(|s| match backend::chi_at(m, s, phi) {
            Ok(chi) => {
                let vals = if phi > 0.0 {
                    lv.iter()
                        .map(|&l| backend::diffusion_dense(m, phi, l))
                        .collect()
                } else {
                    with_chi(chi)
                };
                (s.name(), Some(chi), vals)
            }
            Err(e) => {
                warn(chi_column(s), &e, &MechAt(m));
                (s.name(), None, Vec::new())
            }
        })
        .collect()
}

/// Shared body of `diffusion` and `lambda-factor`: `pick` chooses the result columns
/// (named by `names`) among `[D0*, Dp*, DT*, Lambda]`.
fn tracer_table(
    a: &DiffusionFlags,
    title: &str,
    names: &[&str],
    pick: &[usize],
) -> anyhow::Result<Table> {
    let given = chi_list(&a.chi).map_err(input_error)?;
    let lv = levels(a.sonine, &a.order)?;
    let mut cols = vec!["phi".to_string(), "case".to_string(), "chi".to_string()];
    for l in &lv {
        for q in names {
            cols.push(format!("{q}_{}", l.name()));
        }
    }
    let colrefs: Vec<&str> = cols.iter().map(String::as_str).collect();
    let (mut t, points) = mech_table(title, &a.imp, 2, &colrefs)?;
    let phis = phi_list(&a.phi, &dims_of(&points)).map_err(input_error)?;
    let n_chi = given.as_ref().map_or(3, Vec::len);
    check_product_size(&[points.len(), phis.len(), n_chi]).map_err(input_error)?;
    no_order_with_phi_for_disks(&a.order, &phis, &dims_of(&points))?;
    if given.is_some() && phis.iter().any(|&p| p > 0.0) {
        return Err(input_error(
            "invalid --chi with --phi > 0: a given temperature ratio is supported for the \
             dilute gas only (phi = 0); the Enskog theory needs chi_I(phi) and its density \
             derivative",
        ));
    }
    for m in &points {
        for &phi in &phis {
            for (case, chi, vals) in diffusion_rows(m, phi, a, &given, &lv) {
                let mut row = mechanics_values(m);
                row.push(phi.into());
                row.push(case.into());
                row.push(chi.into());
                for (k, &l) in lv.iter().enumerate() {
                    match vals.get(k) {
                        Some(Ok(v)) => row.extend(pick.iter().map(|&j| Value::Num(v[j]))),
                        Some(Err(e)) => {
                            warn(&format!("tracer diffusion ({})", l.name()), e, &MechAt(m));
                            row.extend(pick.iter().map(|_| Value::Missing));
                        }
                        None => row.extend(pick.iter().map(|_| Value::Missing)),
                    }
                }
                t.push(row);
            }
        }
    }
    Ok(t)
}

/// `granseg theory diffusion`.
pub fn diffusion(a: &DiffusionFlags) -> anyhow::Result<Table> {
    let mut t = tracer_table(
        a,
        "Reduced NS tracer diffusion coefficients (white-noise heated gas)",
        &["D0_star", "Dp_star", "DT_star"],
        &[0, 1, 2],
    )?;
    t.note(
        "j0 = -m0 n0 (D0 grad ln x0 + Dp grad ln p + DT grad ln T), x0 = n0/n; \
         reduced D* = m nu D/T; Lambda = DT/D0.",
    );
    Ok(t)
}

/// `granseg theory lambda-factor`.
pub fn lambda_factor(a: &DiffusionFlags) -> anyhow::Result<Table> {
    tracer_table(
        a,
        "Thermal diffusion factor Lambda (bulk, uniform pressure; > 0: impurity to the cold wall)",
        &["Lambda"],
        &[3],
    )
}

/// `granseg theory marginal`.
pub fn marginal(a: &MarginalFlags) -> anyhow::Result<Table> {
    let imp = ImpurityFlags {
        gas: a.gas.clone(),
        alpha0: a.alpha0.clone(),
        mu: "1".into(),
        omega: "1".into(),
    };
    // (d, alpha, alpha0) triples; the omega list is passed whole to the curve
    let bases = imp.points_with_mu(None).map_err(input_error)?;
    let omegas = parse_list("omega", &a.omega, Domain::Positive).map_err(input_error)?;
    let srcs = match a.case {
        CaseArg::All => vec![ChiSource::I, ChiSource::II],
        c => sources(c),
    };
    let lv = levels(a.sonine, &a.order)?;
    let phis = phi_list(&a.phi, &dims_of(&bases)).map_err(input_error)?;
    no_order_with_phi_for_disks(&a.order, &phis, &dims_of(&bases))?;
    check_product_size(&[bases.len(), phis.len(), omegas.len(), 3]).map_err(input_error)?;
    let cols = [
        "d", "alpha", "alpha0", "phi", "case", "sonine", "omega", "root", "mu",
    ];
    let mut t = Table::new(cols)
        .with_title(format!(
            "Marginal segregation curve Lambda = 0 in the (omega, mu) plane (mu in [{}, {}])",
            granseg_theory::diffusion::MU_MIN,
            granseg_theory::diffusion::MU_MAX
        ))
        .with_inputs(7);
    for m in &bases {
        for &phi in &phis {
            for &s in &srcs {
                for &l in &lv {
                    let head = |omega: f64| -> Vec<Value> {
                        vec![
                            m.d.get().into(),
                            m.alpha.into(),
                            m.impurity.alpha0.into(),
                            phi.into(),
                            s.name().into(),
                            l.name().into(),
                            omega.into(),
                        ]
                    };
                    let curve =
                        backend::marginal(m.d, m.alpha, m.impurity.alpha0, &omegas, s, l, phi);
                    match curve {
                        Ok(curve) => {
                            for (omega, mus) in curve {
                                if mus.is_empty() {
                                    let mut row = head(omega);
                                    row.extend([Value::Missing, Value::Missing]);
                                    t.push(row);
                                }
                                for (k, mu) in mus.into_iter().enumerate() {
                                    let mut row = head(omega);
                                    row.extend([Value::Int(k as i64 + 1), mu.into()]);
                                    t.push(row);
                                }
                            }
                        }
                        Err(e) => {
                            let what = format!("marginal curve ({}, case {})", l.name(), s.name());
                            let at = format!(
                                "d = {}, alpha = {}, alpha0 = {}, phi = {phi}",
                                m.d, m.alpha, m.impurity.alpha0
                            );
                            warn(&what, &e, &at);
                            for &omega in &omegas {
                                let mut row = head(omega);
                                row.extend([Value::Missing, Value::Missing]);
                                t.push(row);
                            }
                        }
                    }
                }
            }
        }
    }
    t.note("root: index of the root at that omega (empty when Lambda has no sign change).");
    t.note("Lambda > 0 (impurity to the cold wall) on one side of the curve, < 0 on the other.");
    Ok(t)
}
