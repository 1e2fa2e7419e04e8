//! Evaluating a compiled tape or state derivative allocates nothing per call: a counting global
//! allocator sees zero allocations across thousands of calls once the workspace exists.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::{Dual, StateDerivative};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: forwarding the caller's layout to the system allocator, as GlobalAlloc requires.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is global: tests that read it run one at a time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn no_allocation_per_call() {
    let _one_at_a_time = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let chain = models::n_pendulum_cart(5);
    let rhs = StateDerivative::new(&kane(&chain.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&chain.parameters()).unwrap();
    let mut ws = rhs.workspace();
    let mut x = vec![0.1; rhs.layout().n_states()];
    let mut dx = vec![0.0; x.len()];
    let tape = rhs.tape();
    let mut tws = tape.workspace::<f64>();
    let input = vec![0.3; tape.n_inputs()];
    let mut out = vec![0.0; tape.n_outputs()];
    let mut dws = rhs.workspace_for::<Dual>();
    let dinput = vec![Dual::variable(0.2); tape.n_inputs()];
    let mut ddx = vec![Dual::default(); x.len()];

    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for k in 0..2000 {
        x[0] = k as f64 * 1e-3;
        rhs.eval(&mut ws, 0.0, &x, &[0.5], &p, &mut dx).unwrap();
        tape.eval(&mut tws, &input, &mut out).unwrap();
        rhs.eval_inputs(&mut dws, &dinput, &mut ddx).unwrap();
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "{} allocations in 6,000 calls", after - before);
    // The counter does count: making a workspace allocates.
    let _fresh = rhs.workspace();
    assert!(ALLOCATIONS.load(Ordering::SeqCst) > after);
}

#[test]
fn constrained_evaluation_and_projection_allocate_nothing() {
    let _one_at_a_time = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let fb = models::four_bar();
    let rhs = symdyn::numeric::ConstrainedStateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let mut x = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    let mut ws = rhs.workspace();
    let mut dx = vec![0.0; x.len()];
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for k in 0..2000 {
        rhs.eval(&mut ws, 0.0, &x, &[], &p, &mut dx).unwrap();
        x[0] += 1e-4 * (k % 7) as f64;
        rhs.project(&mut ws, 0.0, &mut x, &p, 1e-12).unwrap();
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "{} allocations in 4,000 calls", after - before);
}
