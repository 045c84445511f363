//! The request and response types shared by several routes: the `model` and `swing` objects
//! clients send and the `ImpactState` record they get back.
//!
//! Requests are parsed, not validated: each `*Spec` converts with `TryFrom` into the solver's
//! validated type, and the solver's constructors are the one place the physics' rules live.

pub mod impact;
pub mod model;
pub mod swing;

/// Defines a response record that mirrors one of the solver's: a struct of numbers (each
/// with its doc, which the OpenAPI document shows) and then other fields, written once; from
/// the same list, its conversion from the solver's record and `numbers()`, every number by its
/// JSON name in the record's order, and `non_finite_field()`.
macro_rules! solver_record {
    (
        $(#[$meta:meta])*
        pub struct $name:ident from $source:path {
            $( $(#[doc = $doc:expr])* $field:ident, )+
        }
        $( $(#[doc = $other_doc:expr])* $other:ident: $other_ty:ty, )*
    ) => {
        $(#[$meta])*
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: f64, )+
            $( $(#[doc = $other_doc])* pub $other: $other_ty, )*
        }

        impl From<&$source> for $name {
            fn from(s: &$source) -> Self {
                $name {
                    $( $field: s.$field, )+
                    $( $other: s.$other, )*
                }
            }
        }

        impl $name {
            /// The JSON names of every field, in the record's order: a CSV table's header.
            #[allow(dead_code)] // only the records that can make an empty table need it
            pub(crate) const FIELD_NAMES: [&'static str;
                [$(stringify!($field)),+ $(, stringify!($other))*].len()] =
                [$(stringify!($field)),+ $(, stringify!($other))*];

            /// The JSON names of the numbers, in the record's order.
            pub(crate) const NUMBER_NAMES: [&'static str; [$(stringify!($field)),+].len()] =
                [$(stringify!($field)),+];

            /// The numbers, in the order of `NUMBER_NAMES`.
            pub(crate) fn number_values(&self) -> [f64; Self::NUMBER_NAMES.len()] {
                [$(self.$field),+]
            }

            /// Every number by its JSON name, in the record's order.
            pub(crate) fn numbers(&self) -> [(&'static str, f64); Self::NUMBER_NAMES.len()] {
                let values = self.number_values();
                std::array::from_fn(|i| (Self::NUMBER_NAMES[i], values[i]))
            }

            /// The first number that is not finite. Valid inputs of absurd size (a club
            /// 10¹⁵⁰ m long) overflow `f64`; the service answers those with an error, never
            /// with a `null` where a number belongs.
            pub(crate) fn non_finite_field(&self) -> Option<&'static str> {
                $crate::schema::impact::first_non_finite(self.numbers())
            }
        }
    };
}
pub(crate) use solver_record;

pub use impact::ImpactState;
pub use model::{ModelDefaults, ModelSpec};
pub use swing::{SwingInput, SwingSpec, M_PER_IN, M_S_PER_MPH};
