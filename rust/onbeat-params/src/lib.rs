//! The one parameter convention of every onbeat crate (after linfa's `ParamGuard`,
//! `linfa/src/param_guard.rs`).
//!
//! A stage's settings come in two types:
//!
//! - `XParams`: plain data with setters that cannot fail, so that a caller (the CLI, the
//!   Python binding, a test) can fill it in field by field without handling an error at
//!   each step;
//! - `ValidXParams`: the same values after [`ParamGuard::check`] accepted all of them.
//!   Only the valid type runs the stage, so a stage never re-validates its settings and a
//!   bad value is reported once, at the edge, with its name.
//!
//! Like linfa, `XParams` wraps its `ValidXParams` (`struct XParams(ValidXParams)`), so
//! [`ParamGuard::check_ref`] hands out a reference to the checked values without a copy;
//! the unchecked type may keep a convenience method (e.g. `extract`) that checks and
//! then calls the valid one.
//!
//! Why a crate of its own: every crate of the pipeline (rhythm, features, matching, GPDM,
//! re-timing, samples, music, the facade) implements this trait, and they share no other
//! dependency that is about parameters; a trait in, say, onbeat-motion would make the
//! GPDM and the matching depend on motion data they never touch. It has no dependencies.

/// An unchecked set of parameters that can be checked into its valid form.
///
/// `check_ref` and `check` run the same checks.
pub trait ParamGuard {
    /// The checked parameters: the only type that runs the stage.
    type Checked;
    /// Why a value was refused (naming the parameter).
    type Error;

    /// Checks every value and returns a reference to the checked parameters.
    fn check_ref(&self) -> Result<&Self::Checked, Self::Error>;

    /// Checks every value and returns the checked parameters.
    fn check(self) -> Result<Self::Checked, Self::Error>;
}
