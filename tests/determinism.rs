//! Printed results do not depend on creation order, ids, addresses or threads: deriving the same model
//! again (fresh symbols, frames and nodes), or on several threads at once, prints the same text.

use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::models::{n_pendulum_cart, spinning_top};

fn printed(n: usize) -> String {
    let p = n_pendulum_cart(n);
    let k = kane(&p.model).unwrap();
    let l = lagrange(&p.model, Gravity::Potential).unwrap();
    format!("{k}\n{l}\n{}", k.latex())
}

#[test]
fn the_same_model_prints_the_same_equations_every_time() {
    let first = printed(3);
    // Unrelated symbols created in between shift every id.
    let _noise: Vec<_> = (0..100).map(|i| symdyn::symbolic::Symbol::constant(format!("z{i}"))).collect();
    assert_eq!(printed(3), first);
    let threads: Vec<_> = (0..4).map(|_| std::thread::spawn(|| printed(3))).collect();
    for t in threads {
        assert_eq!(t.join().unwrap(), first);
    }
    let top = || format!("{}", kane(&spinning_top().model).unwrap());
    assert_eq!(top(), top());
}
