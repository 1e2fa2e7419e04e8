//! Evaluating a compiled tape or state derivative allocates nothing per call: a counting global
//! allocator sees zero allocations across thousands of calls once the workspace exists.
//!
//! The allocator counts only on a thread that has switched counting on (a thread-local flag), so the
//! test harness's own threads (spawning the next test, printing results) never reach the count: the
//! figure is this thread's allocations and nothing else's, whatever runs beside it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::{Dual, StateDerivative};

struct Counting;

thread_local! {
    /// Whether this thread's allocations are counted, and how many there were. `const` initializers
    /// with no destructor: reading them never allocates, so the allocator may read them.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: a thread being torn down has no locals left; its allocations are not ours.
        if COUNTING.try_with(Cell::get).unwrap_or(false) {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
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

/// The allocations this thread makes while running `f`.
fn allocations_in(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(Cell::get)
}

#[test]
fn no_allocation_per_call() {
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

    let n = allocations_in(|| {
        for k in 0..2000 {
            x[0] = k as f64 * 1e-3;
            rhs.eval(&mut ws, 0.0, &x, &[0.5], &p, &mut dx).unwrap();
            tape.eval(&mut tws, &input, &mut out).unwrap();
            rhs.eval_inputs(&mut dws, &dinput, &mut ddx).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 6,000 calls");
    // The counter does count: making a workspace allocates.
    assert!(allocations_in(|| drop(rhs.workspace())) > 0);
}

#[test]
fn constrained_evaluation_and_projection_allocate_nothing() {
    let fb = models::four_bar();
    let rhs = symdyn::numeric::StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let mut x = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    let mut ws = rhs.workspace();
    let mut dx = vec![0.0; x.len()];
    let n = allocations_in(|| {
        for k in 0..2000 {
            rhs.eval(&mut ws, 0.0, &x, &[], &p, &mut dx).unwrap();
            x[0] += 1e-4 * (k % 7) as f64;
            rhs.project(&mut ws, 0.0, &mut x, &p, 1e-12).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 4,000 calls");
}

/// Allocations on other threads never reach this thread's count (the flaky failure this file had when
/// the counter was process-wide and the harness spawned the next test's thread mid-loop).
#[test]
fn other_threads_allocations_are_not_counted() {
    let n = allocations_in(|| {
        std::thread::scope(|s| {
            s.spawn(|| {
                let v: Vec<Vec<u8>> = (0..1000).map(|k| vec![0u8; k + 1]).collect();
                assert_eq!(v.len(), 1000);
            });
        });
    });
    // Spawning a thread allocates on this one (its handle, its name); the thousand vectors do not.
    assert!(n < 100, "{n} allocations counted, most from another thread");
}
