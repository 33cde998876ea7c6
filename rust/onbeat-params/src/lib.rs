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

/// Setters that store their value as it is, for an `XParams` (the check is
/// [`ParamGuard::check`]'s): `name: Type` gives `pub fn name(mut self, value: Type) ->
/// Self`. With a leading `wrapped;` the value goes into the wrapped valid parameters
/// (`self.0.name`, the `struct XParams(ValidXParams)` form), with `in field;` into a
/// field's field (`self.field.name`), without either into the field (`self.name`). Why a macro: a dozen crates write the same three-line setter per field,
/// and a setter that forgot to store its value, or stored it in the wrong field, is the
/// bug a copy invites.
#[macro_export]
macro_rules! plain_setters {
    (wrapped; $($(#[$doc:meta])* $name:ident: $ty:ty),+ $(,)?) => {
        $(
            $(#[$doc])*
            pub fn $name(mut self, value: $ty) -> Self {
                self.0.$name = value;
                self
            }
        )+
    };
    (in $field:ident; $($(#[$doc:meta])* $name:ident: $ty:ty),+ $(,)?) => {
        $(
            $(#[$doc])*
            pub fn $name(mut self, value: $ty) -> Self {
                self.$field.$name = value;
                self
            }
        )+
    };
    ($($(#[$doc:meta])* $name:ident: $ty:ty),+ $(,)?) => {
        $(
            $(#[$doc])*
            pub fn $name(mut self, value: $ty) -> Self {
                self.$name = value;
                self
            }
        )+
    };
}

#[cfg(test)]
mod tests {
    #[derive(Default)]
    struct Valid {
        a: f64,
        b: usize,
    }
    #[derive(Default)]
    struct Wrapped(Valid);
    impl Wrapped {
        plain_setters!(wrapped; a: f64, b: usize);
    }
    #[derive(Default)]
    struct Plain {
        a: f64,
        b: usize,
    }
    impl Plain {
        plain_setters!(a: f64, b: usize);
    }
    #[derive(Default)]
    struct Nested {
        inner: Plain,
    }
    impl Nested {
        plain_setters!(in inner; a: f64, b: usize);
    }

    #[test]
    fn setters_store_each_value_in_its_own_field() {
        let w = Wrapped::default().a(1.5).b(7);
        assert_eq!((w.0.a, w.0.b), (1.5, 7));
        let p = Plain::default().b(3).a(-2.0);
        assert_eq!((p.a, p.b), (-2.0, 3));
        let n = Nested::default().a(0.25).b(9);
        assert_eq!((n.inner.a, n.inner.b), (0.25, 9));
    }
}
