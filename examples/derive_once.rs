fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let p = symdyn::models::n_pendulum_cart(n);
    std::hint::black_box(symdyn::dynamics::kane(&p.model).unwrap());
    let p = symdyn::models::n_pendulum_cart(n);
    std::hint::black_box(symdyn::dynamics::lagrange(&p.model, symdyn::dynamics::Gravity::Potential).unwrap());
}
