//! Muscles: De Groote et al. (2016)'s musculotendon curves, a rigid-tendon musculotendon actuator along
//! a pathway, and first-order activation dynamics whose activation is a state of the simulation.
//!
//! The formulation is sympy's `biomechanics` module's (its published test values are the check,
//! `tests/system_muscles.rs`): with a rigid tendon the fibre length is
//! `l_M = sqrt((l_MT - l_T_slack)^2 + (l_M_opt sin(alpha_opt))^2)`, its velocity
//! `v_M = v_MT (l_MT - l_T_slack) / l_M`, normalized by `l_M_opt` and by `v_M_max`; the fibre force is
//! `F_M = F_M_max (a fl_act(l~) fv(v~) + fl_pas(l~) + beta v~)` and the tendon's `F_T = F_M cos(alpha_opt)`,
//! pulling the pathway's ends together.

use super::System;
use super::elements::{Applied, ForceElement, not_negative, positive};
use super::pathways::Pathway;
use crate::Error;
use crate::symbolic::{Expr, Symbol};

fn f(v: f64) -> Expr {
    Expr::float(v)
}

/// The tendon force-length curve `fl_T(l~_T) = c0 exp(c3 (l~_T - c1)) - c2`.
pub fn tendon_force_length(l_t: &Expr) -> Expr {
    f(0.2) * (f(33.93669377311689) * (l_t - f(0.995))).exp() - f(0.25)
}

/// The passive fibre force-length curve `(exp(c1 (l~_M - 1) / c0) - 1) / (exp(c1) - 1)`.
pub fn fiber_force_length_passive(l_m: &Expr) -> Expr {
    let (c0, c1) = (0.6, 4.0);
    ((f(c1) * (l_m - Expr::one()) / f(c0)).exp() - Expr::one()) / f(c1.exp() - 1.0)
}

/// The active fibre force-length curve, three Gaussian-like bumps
/// `sum b1 exp(-((l~_M - b2) / (b3 + b4 l~_M))^2 / 2)`.
pub fn fiber_force_length_active(l_m: &Expr) -> Expr {
    let bumps = [(0.814, 1.06, 0.162, 0.0633), (0.433, 0.717, -0.0299, 0.2), (0.1, 1.0, 0.354, 0.0)];
    let parts: Vec<Expr> = bumps
        .iter()
        .map(|&(b1, b2, b3, b4)| {
            let z = (l_m - f(b2)) / (f(b3) + f(b4) * l_m);
            f(b1) * (-(z.powi(2)) / 2).exp()
        })
        .collect();
    Expr::sum(&parts)
}

/// The fibre force-velocity curve `d1 ln(d2 v~ + d3 + sqrt((d2 v~ + d3)^2 + 1)) + d4`.
// De Groote's fitted -0.318 is not 1/pi.
#[allow(clippy::approx_constant)]
pub fn fiber_force_velocity(v_m: &Expr) -> Expr {
    let (d1, d2, d3, d4) = (-0.318, -8.149, -0.374, 0.886);
    let s = f(d2) * v_m + f(d3);
    f(d1) * (&s + (s.powi(2) + Expr::one()).sqrt()).ln() + f(d4)
}

/// First-order activation dynamics (De Groote et al. 2016): excitation `e` (an input) drives activation
/// `a` (a state) with activation and deactivation time constants and a smoothing sharpness `b`:
/// `a' = ((1/2 + f) / (tau_a (1/2 + 3a/2)) + (1/2 + 3a/2)(1/2 - f) / tau_d) (e - a)`,
/// `f = tanh(b (e - a)) / 2`.
#[derive(Clone, Debug)]
pub struct FirstOrderActivation {
    /// The excitation.
    pub excitation: Symbol,
    /// The activation.
    pub activation: Symbol,
    /// Activation time constant (default 0.015 s).
    pub tau_a: Expr,
    /// Deactivation time constant (default 0.060 s).
    pub tau_d: Expr,
    /// Smoothing (default 10).
    pub b: Expr,
}

impl FirstOrderActivation {
    /// The activation of muscle `name`: excitation `e_<name>` (an input), activation `a_<name>`, with
    /// De Groote's constants.
    pub fn de_groote_2016(name: &str) -> FirstOrderActivation {
        FirstOrderActivation {
            excitation: Symbol::input(format!("e_{name}")),
            activation: Symbol::dynamic(format!("a_{name}")),
            tau_a: f(0.015),
            tau_d: f(0.060),
            b: f(10.0),
        }
    }
    /// `a'`.
    pub fn rate(&self) -> Expr {
        let (e, a) = (self.excitation.expr(), self.activation.expr());
        let half = Expr::rational(1, 2);
        let f0 = &half * super::elements::tanh(&(&self.b * (&e - &a)));
        let a1 = &half + Expr::rational(3, 2) * &a;
        let a2 = (&half + &f0) / (&self.tau_a * &a1);
        let a3 = &a1 * (&half - &f0) / &self.tau_d;
        (a2 + a3) * (e - a)
    }
    /// Adds the activation to `sys` as a first-order state and its excitation as an input.
    ///
    /// # Errors
    /// [`Error::InvalidElement`] for a time constant or smoothing that is a number not positive and
    /// finite (a zero `tau_a` divided by an exact zero later, naming nothing).
    pub fn add_to(&self, sys: &mut System) -> Result<(), Error> {
        let el = "first-order activation";
        positive(el, "the activation time constant tau_a must be positive and finite", &self.tau_a)?;
        positive(el, "the deactivation time constant tau_d must be positive and finite", &self.tau_d)?;
        positive(el, "the smoothing b must be positive and finite", &self.b)?;
        sys.first_order_state(&self.activation, self.rate());
        sys.inputs(std::slice::from_ref(&self.excitation));
        Ok(())
    }
}

/// A musculotendon actuator with De Groote et al. (2016)'s curves and a rigid tendon, along a pathway.
///
/// ```
/// use symdyn::system::{FirstOrderActivation, Musculotendon, Pathway, System};
/// let sys = System::new();
/// let insertion = sys.origin().locate("P", sys.newtonian().y() * 3);
/// let act = FirstOrderActivation::de_groote_2016("biceps");
/// let mt = Musculotendon::new(Pathway::linear(sys.origin(), &insertion)?, act.activation.expr(), 500, 0.1, 0.2);
/// // l_MT = 3, so the fibre is 2.8 long: 28 optimal lengths, where the passive curve is huge.
/// assert!(mt.fiber_length()?.to_string().contains("2.8"));
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Musculotendon {
    pathway: Pathway,
    activation: Expr,
    peak_force: Expr,
    optimal_fiber_length: Expr,
    tendon_slack_length: Expr,
    max_fiber_velocity: Expr,
    optimal_pennation: Expr,
    fiber_damping: Expr,
}

impl Musculotendon {
    /// A musculotendon along `pathway` with activation `a`, peak isometric force `F_M_max`, optimal
    /// fibre length `l_M_opt` and tendon slack length `l_T_slack`; sympy's defaults for the rest
    /// (maximal fibre velocity 10, optimal pennation 0, fibre damping 0.1).
    pub fn new(
        pathway: Pathway,
        activation: impl Into<Expr>,
        peak_force: impl Into<Expr>,
        optimal_fiber_length: impl Into<Expr>,
        tendon_slack_length: impl Into<Expr>,
    ) -> Musculotendon {
        Musculotendon {
            pathway,
            activation: activation.into(),
            peak_force: peak_force.into(),
            optimal_fiber_length: optimal_fiber_length.into(),
            tendon_slack_length: tendon_slack_length.into(),
            max_fiber_velocity: f(10.0),
            optimal_pennation: Expr::zero(),
            fiber_damping: f(0.1),
        }
    }
    /// The maximal fibre velocity (normalizes the fibre velocity).
    pub fn max_fiber_velocity(mut self, v: impl Into<Expr>) -> Musculotendon {
        self.max_fiber_velocity = v.into();
        self
    }
    /// The pennation angle at optimal fibre length.
    pub fn optimal_pennation(mut self, alpha: impl Into<Expr>) -> Musculotendon {
        self.optimal_pennation = alpha.into();
        self
    }
    /// The fibre damping coefficient `beta`.
    pub fn fiber_damping(mut self, beta: impl Into<Expr>) -> Musculotendon {
        self.fiber_damping = beta.into();
        self
    }
    /// The fibre length `l_M`.
    ///
    /// # Errors
    /// As for [`Pathway::length`].
    pub fn fiber_length(&self) -> Result<Expr, Error> {
        let l_mt = self.pathway.length()?;
        let across = &self.optimal_fiber_length * self.optimal_pennation.sin();
        Ok(((l_mt - &self.tendon_slack_length).powi(2) + across.powi(2)).sqrt())
    }
    /// The tendon force `F_T` (positive in tension).
    ///
    /// # Errors
    /// As for [`Pathway::length`].
    pub fn tendon_force(&self) -> Result<Expr, Error> {
        let l_mt = self.pathway.length()?;
        let v_mt = l_mt.dt();
        let l_m = self.fiber_length()?;
        let l_m_tilde = &l_m / &self.optimal_fiber_length;
        let v_m = v_mt * (&l_mt - &self.tendon_slack_length) / &l_m;
        let v_m_tilde = v_m / &self.max_fiber_velocity;
        let f_m_tilde = &self.activation * fiber_force_length_active(&l_m_tilde) * fiber_force_velocity(&v_m_tilde)
            + fiber_force_length_passive(&l_m_tilde)
            + &self.fiber_damping * &v_m_tilde;
        Ok(f_m_tilde * &self.peak_force * self.optimal_pennation.cos())
    }
}

impl ForceElement for Musculotendon {
    fn apply(&self, _sys: &System) -> Result<Applied, Error> {
        let el = "musculotendon";
        positive(el, "the peak isometric force must be positive and finite", &self.peak_force)?;
        positive(el, "the optimal fibre length must be positive and finite", &self.optimal_fiber_length)?;
        positive(el, "the maximal fibre velocity must be positive and finite", &self.max_fiber_velocity)?;
        not_negative(el, "the tendon slack length must not be negative", &self.tendon_slack_length)?;
        not_negative(el, "the fibre damping must not be negative", &self.fiber_damping)?;
        not_negative(el, "the optimal pennation must lie in [0, pi/2)", &self.optimal_pennation)?;
        if self.optimal_pennation.as_number().is_some_and(|n| n.to_f64() >= std::f64::consts::FRAC_PI_2) {
            return Err(Error::InvalidElement {
                element: el,
                why: "the optimal pennation must lie in [0, pi/2)",
                value: self.optimal_pennation.to_string(),
            });
        }
        // Tension pulls the ends together: a negative force along the pathway.
        let tension = self.tendon_force()?;
        Ok(Applied {
            loads: self.pathway.loads(&-&tension)?,
            potential: None,
            pathways: vec![("musculotendon".to_string(), self.pathway.clone(), tension)],
            gaps: Vec::new(),
        })
    }
}
