//! Tapes compiled to machine code at run time by Cranelift (cargo feature `jit`): compiled speed
//! without a compiler round-trip. Pure Rust; elementary functions are calls back into Rust's `f64`.
//!
//! This is the one module with `unsafe`: calling generated machine code cannot be checked by the
//! compiler. What makes each call sound is stated where it happens; in short, the code reads exactly
//! `n_inputs` values and writes exactly `n_outputs`, and every call passes buffers of those lengths.
//! The reason to have it at all is measured in `BENCHMARKS.md` (`rhs_speed`, backend `jit`).

#![allow(unsafe_code)]

use crate::Error;
use crate::numeric::compile::tape::{Instr, Tape};
use crate::numeric::eval::layout::Parameters;
use crate::numeric::eval::outputs::{Outputs, OutputsWorkspace};
use crate::numeric::eval::rhs::{RhsWorkspace, StateDerivative};
use crate::symbolic::Func;
use cranelift_codegen::ir::{AbiParam, InstBuilder, MemFlags, UserFuncName, types};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{Linkage, Module, default_libcall_names};

/// Instructions per block of the generated function (see `JitFunction::compile`).
const JIT_BLOCK: usize = 2048;

extern "C" fn jit_sin(x: f64) -> f64 {
    x.sin()
}
extern "C" fn jit_cos(x: f64) -> f64 {
    x.cos()
}
extern "C" fn jit_tan(x: f64) -> f64 {
    x.tan()
}
extern "C" fn jit_exp(x: f64) -> f64 {
    x.exp()
}
extern "C" fn jit_ln(x: f64) -> f64 {
    x.ln()
}
extern "C" fn jit_sign(x: f64) -> f64 {
    crate::symbolic::sign(x)
}
extern "C" fn jit_powi(x: f64, n: i32) -> f64 {
    x.powi(n)
}
extern "C" fn jit_powf(x: f64, e: f64) -> f64 {
    x.powf(e)
}
extern "C" fn jit_atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

type Entry = extern "C" fn(*const f64, *mut f64);

/// A tape compiled to machine code: `f(input, out)` with the tape's input and output lengths.
///
/// ```
/// use symdyn::numeric::{JitFunction, Tape};
/// use symdyn::symbolic::Symbol;
/// let x = Symbol::coordinate("x");
/// let tape = Tape::compile(&[x.expr().sin() * 2 + x.expr().powi(3)], &[x.expr()])?;
/// let f = JitFunction::compile(&tape)?;
/// let mut out = [0.0];
/// f.call(&[0.5], &mut out)?;
/// assert!((out[0] - (2.0 * 0.5f64.sin() + 0.125)).abs() < 1e-15);
/// # Ok::<(), symdyn::Error>(())
/// ```
pub struct JitFunction {
    module: Option<JITModule>,
    entry: Entry,
    n_inputs: usize,
    n_outputs: usize,
}

impl std::fmt::Debug for JitFunction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "JitFunction({} inputs, {} outputs)", self.n_inputs, self.n_outputs)
    }
}

// SAFETY: the compiled code is immutable after finalization and touches only the buffers passed to
// each call; the module is only freed on drop, when no call can be running.
unsafe impl Send for JitFunction {}
// SAFETY: as above: calls share nothing but the read-only machine code.
unsafe impl Sync for JitFunction {}

fn jit_error(e: impl std::fmt::Display) -> Error {
    Error::Jit { reason: e.to_string() }
}

impl JitFunction {
    /// Compiles `tape`.
    ///
    /// # Errors
    /// [`Error::Jit`] when the host is not supported by Cranelift or code generation fails.
    pub fn compile(tape: &Tape) -> Result<JitFunction, Error> {
        let mut flags = settings::builder();
        flags.set("opt_level", "speed").map_err(jit_error)?;
        flags.set("use_colocated_libcalls", "false").map_err(jit_error)?;
        flags.set("is_pic", "false").map_err(jit_error)?;
        // Stack probes, inline (no runtime helper): a tape with thousands of spilled values has a
        // frame larger than a guard page, and without probes a call on a small thread stack
        // (64 KiB) jumped past the guard and crashed without Rust's stack-overflow message.
        flags.set("enable_probestack", "true").map_err(jit_error)?;
        flags.set("probestack_strategy", "inline").map_err(jit_error)?;
        let isa =
            cranelift_native::builder().map_err(jit_error)?.finish(settings::Flags::new(flags)).map_err(jit_error)?;
        let mut jb = JITBuilder::with_isa(isa, default_libcall_names());
        let unary: [(&str, *const u8); 6] = [
            ("symdyn_sin", jit_sin as *const u8),
            ("symdyn_cos", jit_cos as *const u8),
            ("symdyn_tan", jit_tan as *const u8),
            ("symdyn_exp", jit_exp as *const u8),
            ("symdyn_ln", jit_ln as *const u8),
            ("symdyn_sign", jit_sign as *const u8),
        ];
        for (name, ptr) in unary {
            jb.symbol(name, ptr);
        }
        jb.symbol("symdyn_powi", jit_powi as *const u8);
        jb.symbol("symdyn_powf", jit_powf as *const u8);
        jb.symbol("symdyn_atan2", jit_atan2 as *const u8);
        let mut module = JITModule::new(jb);
        let ptr = module.target_config().pointer_type();

        let mut sig1 = module.make_signature();
        sig1.params.push(AbiParam::new(types::F64));
        sig1.returns.push(AbiParam::new(types::F64));
        let mut sig2 = module.make_signature();
        sig2.params.push(AbiParam::new(types::F64));
        sig2.params.push(AbiParam::new(types::F64));
        sig2.returns.push(AbiParam::new(types::F64));
        let mut sig_powi = module.make_signature();
        sig_powi.params.push(AbiParam::new(types::F64));
        sig_powi.params.push(AbiParam::new(types::I32));
        sig_powi.returns.push(AbiParam::new(types::F64));
        let mut declare = |name: &str, sig: &cranelift_codegen::ir::Signature| {
            module.declare_function(name, Linkage::Import, sig).map_err(jit_error)
        };
        // The C library's functions where the host has them (found by the JIT's symbol lookup): one call
        // instead of two through a Rust wrapper; the wrappers elsewhere.
        let libm = cfg!(all(unix, not(target_os = "macos")));
        let pick = |c: &'static str, ours: &'static str| if libm { c } else { ours };
        let f_sin = declare(pick("sin", "symdyn_sin"), &sig1)?;
        let f_cos = declare(pick("cos", "symdyn_cos"), &sig1)?;
        let f_tan = declare(pick("tan", "symdyn_tan"), &sig1)?;
        let f_exp = declare(pick("exp", "symdyn_exp"), &sig1)?;
        let f_ln = declare(pick("log", "symdyn_ln"), &sig1)?;
        let f_sign = declare("symdyn_sign", &sig1)?;
        let f_powi = declare("symdyn_powi", &sig_powi)?;
        let f_powf = declare(pick("pow", "symdyn_powf"), &sig2)?;
        let f_atan2 = declare(pick("atan2", "symdyn_atan2"), &sig2)?;

        let mut sig = module.make_signature();
        sig.params.push(AbiParam::new(ptr));
        sig.params.push(AbiParam::new(ptr));
        let id = module.declare_function("symdyn_tape", Linkage::Local, &sig).map_err(jit_error)?;
        let mut ctx = module.make_context();
        ctx.func.signature = sig;
        ctx.func.name = UserFuncName::user(0, id.as_u32());
        let mut fctx = FunctionBuilderContext::new();
        {
            let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
            let block = b.create_block();
            b.append_block_params_for_function_params(block);
            b.switch_to_block(block);
            let (pin, pout) = (b.block_params(block)[0], b.block_params(block)[1]);
            let refs: Vec<_> = [f_sin, f_cos, f_tan, f_exp, f_ln, f_sign, f_powi, f_powf, f_atan2]
                .iter()
                .map(|f| module.declare_func_in_func(*f, b.func))
                .collect();
            let flags = MemFlags::trusted();
            // Each output is stored as soon as its value exists: stored at the end, every output was
            // live across the whole function (40,000 outputs: 56 s in the register allocator).
            let mut outputs_of: Vec<Vec<usize>> =
                vec![Vec::new(); tape.first_result_slot() + tape.instructions().len()];
            for (k, s) in tape.output_slots().iter().enumerate() {
                outputs_of[*s as usize].push(k);
            }
            let store_outputs = |b: &mut FunctionBuilder, slot: usize, v: cranelift_codegen::ir::Value| {
                for &k in &outputs_of[slot] {
                    b.ins().store(flags, v, pout, (8 * k) as i32);
                }
            };
            // The program in blocks of JIT_BLOCK instructions: a value used in a later block than its
            // own is stored to a stack slot once and loaded again where a later block first needs it
            // (inputs are read again from the input, constants made again), so that no value lives
            // across the whole function. One live range per value over 70,000 instructions kept
            // Cranelift's register allocator busy for 53 s; by blocks it is linear.
            let first = tape.first_result_slot();
            let code = tape.instructions();
            let n_inputs = tape.n_inputs();
            let mut last_block = vec![0usize; first + code.len()];
            for (k, ins) in code.iter().enumerate() {
                for op in ins.operands().into_iter().flatten() {
                    let l = &mut last_block[op as usize];
                    *l = (*l).max(k / JIT_BLOCK);
                }
            }
            let mut spill = vec![u32::MAX; first + code.len()];
            let mut n_spilled = 0u32;
            for k in 0..code.len() {
                if last_block[first + k] > k / JIT_BLOCK {
                    spill[first + k] = n_spilled;
                    n_spilled += 1;
                }
            }
            let slot = (n_spilled > 0).then(|| {
                b.create_sized_stack_slot(cranelift_codegen::ir::StackSlotData::new(
                    cranelift_codegen::ir::StackSlotKind::ExplicitSlot,
                    8 * n_spilled,
                    3,
                ))
            });
            let mut vals: Vec<Option<cranelift_codegen::ir::Value>> = vec![None; first + code.len()];
            let constants = tape.constants();
            let get = |b: &mut FunctionBuilder, vals: &mut Vec<Option<cranelift_codegen::ir::Value>>, s: u32| {
                let s = s as usize;
                if let Some(v) = vals[s] {
                    return v;
                }
                let v = if s < n_inputs {
                    b.ins().load(types::F64, flags, pin, (8 * s) as i32)
                } else if s < first {
                    b.ins().f64const(constants[s - n_inputs])
                } else {
                    let ss = slot.expect("a spilled value has a slot");
                    b.ins().stack_load(types::F64, ss, (8 * spill[s]) as i32)
                };
                vals[s] = Some(v);
                v
            };
            // Outputs that are inputs or constants.
            for s in 0..first {
                if !outputs_of[s].is_empty() {
                    let v = get(&mut b, &mut vals, s as u32);
                    store_outputs(&mut b, s, v);
                }
            }
            for (k, ins) in code.iter().enumerate() {
                if k > 0 && k % JIT_BLOCK == 0 {
                    vals.iter_mut().for_each(|v| *v = None);
                }
                let mut operand = [None; 3];
                for (i, op) in ins.operands().into_iter().enumerate() {
                    if let Some(op) = op {
                        operand[i] = Some(get(&mut b, &mut vals, op));
                    }
                }
                let v = |i: usize| operand[i].expect("an operand");
                let call = |f: usize, args: &[cranelift_codegen::ir::Value], b: &mut FunctionBuilder| {
                    let c = b.ins().call(refs[f], args);
                    b.inst_results(c)[0]
                };
                let r = match *ins {
                    Instr::Add(..) => b.ins().fadd(v(0), v(1)),
                    Instr::Sub(..) => b.ins().fsub(v(0), v(1)),
                    Instr::Mul(..) => b.ins().fmul(v(0), v(1)),
                    Instr::Div(..) => b.ins().fdiv(v(0), v(1)),
                    Instr::Neg(..) => b.ins().fneg(v(0)),
                    Instr::Sqrt(..) => b.ins().sqrt(v(0)),
                    Instr::Call(Func::Abs, _) => b.ins().fabs(v(0)),
                    Instr::Call(f, _) => {
                        let k = match f {
                            Func::Sin => 0,
                            Func::Cos => 1,
                            Func::Tan => 2,
                            Func::Exp => 3,
                            Func::Ln => 4,
                            Func::Sign => 5,
                            Func::Abs => unreachable!("handled above"),
                            Func::Atan2 => 8,
                        };
                        if k == 8 {
                            let one = b.ins().f64const(1.0);
                            call(8, &[v(0), one], &mut b)
                        } else {
                            call(k, &[v(0)], &mut b)
                        }
                    }
                    Instr::Powi(_, n) => {
                        let n = b.ins().iconst(types::I32, i64::from(n));
                        call(6, &[v(0), n], &mut b)
                    }
                    Instr::Powf(..) => call(7, &[v(0), v(1)], &mut b),
                    Instr::Atan2(..) => call(8, &[v(0), v(1)], &mut b),
                    Instr::MulAdd(..) => {
                        let p = b.ins().fmul(v(0), v(1));
                        b.ins().fadd(p, v(2))
                    }
                    Instr::SubMul(..) => {
                        let p = b.ins().fmul(v(0), v(1));
                        b.ins().fsub(v(2), p)
                    }
                    Instr::MulSub(..) => {
                        let p = b.ins().fmul(v(0), v(1));
                        b.ins().fsub(p, v(2))
                    }
                };
                let s = first + k;
                store_outputs(&mut b, s, r);
                if spill[s] != u32::MAX {
                    b.ins().stack_store(r, slot.expect("a slot"), (8 * spill[s]) as i32);
                }
                vals[s] = Some(r);
            }
            b.ins().return_(&[]);
            b.seal_all_blocks();
            b.finalize();
        }
        module.define_function(id, &mut ctx).map_err(jit_error)?;
        module.clear_context(&mut ctx);
        module.finalize_definitions().map_err(jit_error)?;
        let code = module.get_finalized_function(id);
        // SAFETY: `code` is the finalized entry of a function declared with the signature
        // (pointer, pointer) -> () in the host's default calling convention, which is what
        // `extern "C" fn(*const f64, *mut f64)` is on every host Cranelift supports natively.
        let entry = unsafe { std::mem::transmute::<*const u8, Entry>(code) };
        Ok(JitFunction { module: Some(module), entry, n_inputs: tape.n_inputs(), n_outputs: tape.n_outputs() })
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    /// Runs the compiled code.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] when a buffer's length is not the tape's.
    #[inline]
    pub fn call(&self, input: &[f64], out: &mut [f64]) -> Result<(), Error> {
        if input.len() != self.n_inputs {
            return Err(Error::LengthMismatch { what: "jit inputs", expected: self.n_inputs, got: input.len() });
        }
        if out.len() != self.n_outputs {
            return Err(Error::LengthMismatch { what: "jit outputs", expected: self.n_outputs, got: out.len() });
        }
        // The code reads input[0..n_inputs] and writes out[0..n_outputs], both checked just above, and
        // the module that owns it lives as long as `self`.
        (self.entry)(input.as_ptr(), out.as_mut_ptr());
        Ok(())
    }
}

impl Drop for JitFunction {
    fn drop(&mut self) {
        if let Some(m) = self.module.take() {
            // SAFETY: the only pointer into the module's code is `self.entry`, which dies with `self`.
            unsafe { m.free_memory() };
        }
    }
}

impl StateDerivative {
    /// The same state derivative with [`StateDerivative::eval`] running machine code (feature `jit`):
    /// its [`StateDerivative::fused_tape`] compiled by Cranelift, for any model (a constrained
    /// system's elimination of the dependent speeds is unrolled in it). Where its pivots cannot be
    /// used (an indefinite mass matrix, constraints whose elimination needs pivoting at the state) the
    /// interpreter answers instead; dual numbers ([`StateDerivative::eval_inputs`], linearization)
    /// always interpret.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::StateDerivative;
    /// let cp = symdyn::models::cart_pole();
    /// let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    /// let jit = rhs.clone().with_jit()?;
    /// let p = rhs.layout().parameters_from(&cp.parameters())?;
    /// let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
    /// jit.eval(&mut jit.workspace(), 0.0, &[0.0, 0.1, 0.0, 0.0], &[0.0], &p, &mut a)?;
    /// rhs.eval(&mut rhs.workspace(), 0.0, &[0.0, 0.1, 0.0, 0.0], &[0.0], &p, &mut b)?;
    /// assert!((a[3] - b[3]).abs() < 1e-12);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Jit`] when code generation fails.
    pub fn with_jit(mut self) -> Result<StateDerivative, Error> {
        self.set_jit(Some(std::sync::Arc::new(JitFunction::compile(&self.fused_tape())?)));
        Ok(self)
    }

    /// The machine code of [`StateDerivative::with_jit`]: `[x; r; p; t] -> [x'; pivots]`.
    pub fn jit_function(&self) -> Option<&JitFunction> {
        self.jit()
    }

    /// `x'` by the machine code, the checks of `eval` made; the interpreter where the pivots fail.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval_jit(
        &self,
        f: &JitFunction,
        ws: &mut RhsWorkspace,
        t: f64,
        x: &[f64],
        r: &[f64],
        pv: &[f64],
        dx: &mut [f64],
    ) -> Result<(), Error> {
        let ns = x.len();
        ws.jit_in.clear();
        ws.jit_in.extend(x.iter().chain(r).chain(pv).chain(std::iter::once(&t)));
        f.call(&ws.jit_in, &mut ws.jit_out)?;
        let (nm, na) = self.n_pivots();
        match self.check_pivots(&ws.jit_out[ns..ns + nm + na], x) {
            Ok(c) => {
                dx.copy_from_slice(&ws.jit_out[..ns]);
                ws.set_last(crate::numeric::eval::solve::SolveInfo {
                    factorization: crate::numeric::eval::solve::Factorization::Ldlt,
                    condition: c,
                });
                Ok(())
            }
            Err(Error::SingularMassMatrix { .. } | Error::ConstraintSingular { .. }) => {
                self.eval_interpreted(ws, t, x, r, pv, dx)
            }
            Err(e) => Err(e),
        }
    }
}

/// [`Outputs`] compiled to machine code ([`Outputs::with_jit`]); evaluated with the same arguments
/// and checks.
#[derive(Debug)]
pub struct JitOutputs {
    outputs: Outputs,
    function: JitFunction,
}

impl Outputs {
    /// The same outputs as machine code (feature `jit`).
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::Outputs;
    /// let cp = symdyn::models::cart_pole();
    /// let eom = kane(&cp.model)?;
    /// let m = Outputs::mass_matrix(&eom)?;
    /// let jit = m.clone().with_jit()?;
    /// let p = m.layout().parameters_from(&cp.parameters())?;
    /// let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
    /// let x = [0.0, 0.3, 0.0, 0.0];
    /// m.eval(&mut m.workspace(), 0.0, &x, &[0.0], &p, &[], &mut a)?;
    /// jit.eval(&mut m.workspace(), 0.0, &x, &[0.0], &p, &[], &mut b)?;
    /// assert_eq!(a, b);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Jit`] when code generation fails.
    pub fn with_jit(self) -> Result<JitOutputs, Error> {
        let function = JitFunction::compile(self.tape())?;
        Ok(JitOutputs { outputs: self, function })
    }
}

impl JitOutputs {
    /// The outputs compiled.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }
    /// The machine code: `[x; r; p; t; a] -> outputs`.
    pub fn function(&self) -> &JitFunction {
        &self.function
    }
    /// As [`Outputs::eval`], by the machine code (a workspace from [`Outputs::workspace`]).
    ///
    /// # Errors
    /// As for [`Outputs::eval`].
    #[allow(clippy::too_many_arguments)]
    pub fn eval(
        &self,
        ws: &mut OutputsWorkspace,
        t: f64,
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        a: &[f64],
        out: &mut [f64],
    ) -> Result<(), Error> {
        if ws.input.len() != self.function.n_inputs() {
            return Err(Error::ForeignWorkspace { what: "outputs workspace", maker: "Outputs::workspace" });
        }
        self.outputs.fill_input(&mut ws.input, t, x, r, p, a, out.len())?;
        self.function.call(&ws.input, out)
    }
}
