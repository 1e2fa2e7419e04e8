//! Sections 30.4 to 30.11 of the cart-pole chapter, symbolically: generalized forces, kinetic energy,
//! the Newton-Euler summary and its solution, Kane's and Lagrange's equations and the matrix form.
//! Every expected expression is written here from the chapter's text.

use symdyn::dynamics::{Gravity, generalized_active_forces, generalized_effective_forces, kane, lagrange};
use symdyn::models::{CartPole, cart_pole};
use symdyn::symbolic::Expr;

struct S {
    th: Expr,
    xd: Expr,
    thd: Expr,
    xdd: Expr,
    thdd: Expr,
    m_a: Expr,
    m_b: Expr,
    l: Expr,
    izz: Expr,
    g: Expr,
    f_c: Expr,
    r_x: Expr,
    r_y: Expr,
    normal: Expr,
}

fn symbols(cp: &CartPole) -> S {
    S {
        th: cp.theta.expr(),
        xd: cp.x.dt_n(1),
        thd: cp.theta.dt_n(1),
        xdd: cp.x.dt_n(2),
        thdd: cp.theta.dt_n(2),
        m_a: cp.m_a.expr(),
        m_b: cp.m_b.expr(),
        l: cp.l.expr(),
        izz: cp.i_zz.expr(),
        g: cp.g.expr(),
        f_c: cp.f_c.expr(),
        r_x: cp.r_x.expr(),
        r_y: cp.r_y.expr(),
        normal: cp.normal.expr(),
    }
}

fn same(a: &Expr, b: &Expr) -> bool {
    a.is_equivalent(b).unwrap()
}

#[test]
fn generalized_forces_30_8() {
    let cp = cart_pole();
    let s = symbols(&cp);
    let fr = generalized_active_forces(&cp.model).unwrap();
    assert_eq!(fr[0], s.f_c);
    assert_eq!(fr[1], &s.m_b * &s.g * &s.l * s.th.sin());
}

#[test]
fn kinetic_energy_30_9() {
    let cp = cart_pole();
    let s = symbols(&cp);
    let chapter = &s.m_a * s.xd.powi(2) / 2
        + &s.m_b / 2 * (s.xd.powi(2) + 2 * &s.l * &s.xd * &s.thd * s.th.cos() + (&s.thd * &s.l).powi(2))
        + &s.izz * s.thd.powi(2) / 2;
    let k = cp.model.kinetic_energy().unwrap();
    assert_eq!(k.expand().unwrap(), chapter.expand().unwrap());
}

#[test]
fn generalized_effective_forces_30_10() {
    let cp = cart_pole();
    let s = symbols(&cp);
    let frs = generalized_effective_forces(&cp.model).unwrap();
    let (c, sn) = (s.th.cos(), s.th.sin());
    let fx = (&s.m_a + &s.m_b) * &s.xdd + &s.m_b * (&s.l * &c * &s.thdd - &s.l * &sn * s.thd.powi(2));
    let ft = &s.m_b * &s.l * &c * &s.xdd + (&s.izz + &s.m_b * s.l.powi(2)) * &s.thdd;
    assert_eq!(frs[0].expand().unwrap(), fx.expand().unwrap());
    assert_eq!(frs[1].expand().unwrap(), ft.expand().unwrap());
}

fn check_matrix_form(eom: &symdyn::dynamics::Eom, s: &S) {
    // 30.11: [1; 0] F_c = M [x''; theta''] + [-m_B L sin(theta) theta'^2; -m_B g L sin(theta)],
    // i.e. M u' = f with f = [F_c; 0] - that vector.
    let m = eom.mass_matrix();
    let mbl_c = &s.m_b * &s.l * s.th.cos();
    assert_eq!(m[(0, 0)], &s.m_a + &s.m_b);
    assert_eq!(m[(0, 1)], mbl_c);
    assert_eq!(m[(1, 0)], mbl_c);
    assert_eq!(m[(1, 1)], &s.izz + &s.m_b * s.l.powi(2));
    let chapter_vector = [-(&s.m_b * &s.l * s.th.sin() * s.thd.powi(2)), -(&s.m_b * &s.g * &s.l * s.th.sin())];
    let f = eom.forcing();
    assert_eq!(f[0], &s.f_c - &chapter_vector[0]);
    assert_eq!(f[1], Expr::zero() - &chapter_vector[1]);
    assert_eq!(eom.speed_derivatives(), &[s.xdd.clone(), s.thdd.clone()]);
}

#[test]
fn kanes_equations_and_matrix_form_30_10_30_11() {
    let cp = cart_pole();
    let s = symbols(&cp);
    let eom = kane(&cp.model).unwrap();
    check_matrix_form(&eom, &s);
    // The boxed equations: F_r = F_r*.
    let eqs = eom.residuals();
    let (c, sn) = (s.th.cos(), s.th.sin());
    let first = (&s.m_a + &s.m_b) * &s.xdd + &s.m_b * (&s.l * &c * &s.thdd - &s.l * &sn * s.thd.powi(2)) - &s.f_c;
    let second = &s.m_b * &s.l * &c * &s.xdd + (&s.izz + &s.m_b * s.l.powi(2)) * &s.thdd - &s.m_b * &s.g * &s.l * &sn;
    assert!(same(&eqs[0], &first));
    assert!(same(&eqs[1], &second));
    assert_eq!(eom.inputs(), std::slice::from_ref(&cp.f_c));
    assert_eq!(eom.constants(), &[cp.m_a.clone(), cp.m_b.clone(), cp.l.clone(), cp.i_zz.clone(), cp.g.clone()]);
}

#[test]
fn lagranges_equations_30_9_with_gravity_either_way() {
    let cp = cart_pole();
    let s = symbols(&cp);
    for g in [Gravity::Potential, Gravity::Load] {
        let eom = lagrange(&cp.model, g).unwrap();
        check_matrix_form(&eom, &s);
    }
}

#[test]
fn newton_euler_summary_30_6_and_its_solution() {
    let cp = cart_pole();
    let s = symbols(&cp);
    let (c, sn) = (s.th.cos(), s.th.sin());
    let ne = cp.newton_euler();
    let eqs = ne.equations().unwrap();
    // The chapter's five equations, as lhs - rhs.
    let chapter = [
        &s.f_c - &s.r_x - &s.m_a * &s.xdd,
        &s.normal - &s.m_a * &s.g - &s.r_y,
        &s.r_x - &s.m_b * (&s.xdd + &s.thdd * &s.l * &c - s.thd.powi(2) * &s.l * &sn),
        (&s.r_y - &s.m_b * &s.g) - &s.m_b * (-(&s.thdd * &s.l * &sn) - s.thd.powi(2) * &s.l * &c),
        &s.l * &c * &s.r_x - &s.l * &sn * &s.r_y + &s.izz * &s.thdd,
    ];
    assert_eq!(eqs.len(), 5, "{eqs:?}");
    for (k, want) in chapter.iter().enumerate() {
        let found = eqs.iter().any(|e| same(&e.residual, want) || same(&e.residual, &-want));
        assert!(found, "chapter equation {k}: {want} = 0 not among {eqs:?}");
    }
    // Five unknowns: x'', theta'', R_x, R_y, N. The solution, derived by hand from the summary.
    let sys = ne.system().unwrap();
    assert_eq!(sys.unknowns, vec![s.xdd.clone(), s.thdd.clone(), s.r_x.clone(), s.r_y.clone(), s.normal.clone()]);
    let sol = ne.solve_symbolic().unwrap();
    let d = (&s.m_a + &s.m_b) * (&s.izz + &s.m_b * s.l.powi(2)) - (&s.m_b * &s.l * &c).powi(2);
    let f1 = &s.f_c + &s.m_b * &s.l * &sn * s.thd.powi(2);
    let f2 = &s.m_b * &s.g * &s.l * &sn;
    let xdd = ((&s.izz + &s.m_b * s.l.powi(2)) * &f1 - &s.m_b * &s.l * &c * &f2) / &d;
    let thdd = ((&s.m_a + &s.m_b) * &f2 - &s.m_b * &s.l * &c * &f1) / &d;
    let r_x = &s.m_b * (&xdd + &thdd * &s.l * &c - s.thd.powi(2) * &s.l * &sn);
    let r_y = &s.m_b * &s.g + &s.m_b * (-(&thdd * &s.l * &sn) - s.thd.powi(2) * &s.l * &c);
    let normal = &s.m_a * &s.g + &r_y;
    for (k, want) in [xdd, thdd, r_x, r_y, normal].iter().enumerate() {
        assert!(same(&sol[k], want), "unknown {k}: {} vs {want}", sol[k]);
    }
}
