//! Emitting a compiled program as code: Rust source (`rust`, and `rust_batch` for lanes of states side
//! by side), C99 (`c`), and machine code at run time with Cranelift (`jit`, cargo feature `jit`).

pub(crate) mod c;
#[cfg(feature = "jit")]
pub(crate) mod jit;
pub(crate) mod outputs;
pub(crate) mod rust;
pub(crate) mod rust_batch;
