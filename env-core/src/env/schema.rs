//! The schema of the environment's configuration: each field's name, kind, unit, default, rule
//! and doc line, declared once with [`config_struct!`] beside the struct that holds it
//! (the env's configuration module). The bindings walk `EnvConfig::schema` and read and write
//! fields by their dotted key (`reward.energy`) through `EnvConfig::get` and `EnvConfig::set`,
//! so a field added to a table reaches Python, its docs and the command line without another
//! edit. Checks that span several fields (a control step that is a whole number of physics
//! steps, ranges of randomised parameters, bounds set by a parameter) stay in
//! `EnvConfig::validate`.

use crate::error::ModelError;
use crate::math::Real;
use crate::rng::Rng;

/// A closed interval to draw a value uniformly from (`low == high` is a fixed value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformRange {
    /// Lower end.
    pub low: Real,
    /// Upper end (≥ `low`).
    pub high: Real,
}

impl UniformRange {
    /// The range [`low`, `high`].
    pub const fn new(low: Real, high: Real) -> Self {
        Self { low, high }
    }

    /// One draw from `rng` (always consumes exactly one draw).
    #[inline]
    pub fn sample(&self, rng: &mut Rng) -> Real {
        rng.uniform(self.low, self.high)
    }
}

/// The kind of a config field's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real number.
    Real,
    /// A switch.
    Bool,
    /// A `(low, high)` interval.
    Range,
    /// A `(low, high)` interval or none.
    OptionalRange,
}

impl Kind {
    /// The kind's name as the docs write it: `float`, `bool`, `(low, high)`, `(low, high) | None`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Real => "float",
            Self::Bool => "bool",
            Self::Range => "(low, high)",
            Self::OptionalRange => "(low, high) | None",
        }
    }
}

/// A config value of any [`Kind`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A real number.
    Real(Real),
    /// A switch.
    Bool(bool),
    /// An interval.
    Range(UniformRange),
    /// An interval or none.
    OptionalRange(Option<UniformRange>),
}

impl Value {
    /// The kind of this value.
    pub fn kind(&self) -> Kind {
        match self {
            Self::Real(_) => Kind::Real,
            Self::Bool(_) => Kind::Bool,
            Self::Range(_) => Kind::Range,
            Self::OptionalRange(_) => Kind::OptionalRange,
        }
    }
}

/// A Rust type that a config field can have.
pub trait FieldType: Copy {
    /// Its kind.
    const KIND: Kind;
    /// As a [`Value`].
    fn into_value(self) -> Value;
    /// From a [`Value`] of the same kind (an `OptionalRange` also takes a `Range`).
    fn from_value(value: Value) -> Option<Self>;
}

impl FieldType for Real {
    const KIND: Kind = Kind::Real;
    fn into_value(self) -> Value {
        Value::Real(self)
    }
    fn from_value(value: Value) -> Option<Self> {
        if let Value::Real(v) = value {
            Some(v)
        } else {
            None
        }
    }
}

impl FieldType for bool {
    const KIND: Kind = Kind::Bool;
    fn into_value(self) -> Value {
        Value::Bool(self)
    }
    fn from_value(value: Value) -> Option<Self> {
        if let Value::Bool(v) = value {
            Some(v)
        } else {
            None
        }
    }
}

impl FieldType for UniformRange {
    const KIND: Kind = Kind::Range;
    fn into_value(self) -> Value {
        Value::Range(self)
    }
    fn from_value(value: Value) -> Option<Self> {
        if let Value::Range(v) = value {
            Some(v)
        } else {
            None
        }
    }
}

impl FieldType for Option<UniformRange> {
    const KIND: Kind = Kind::OptionalRange;
    fn into_value(self) -> Value {
        Value::OptionalRange(self)
    }
    fn from_value(value: Value) -> Option<Self> {
        match value {
            Value::OptionalRange(v) => Some(v),
            Value::Range(v) => Some(Some(v)),
            _ => None,
        }
    }
}

/// What a field's value must satisfy (every real number must also be finite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Nothing more (switches).
    Any,
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// In (0, max].
    UpTo(Real),
    /// In [0, max].
    AtMost(Real),
    /// ≥ 0 here; at most the `Params` field of this name, checked by `EnvConfig::validate`
    /// (which knows the parameters).
    AtMostParam(&'static str),
    /// In [0, 1] (probabilities).
    Fraction,
    /// Finite ends, low ≤ high, low > 0 (lengths).
    PositiveRange,
    /// Finite ends, low ≤ high, each end valid for the `Params` field of the same name
    /// (checked by `EnvConfig::validate`, which knows the parameters).
    ParamRange,
}

impl Rule {
    /// The rule in words, as the error messages and the docs write it.
    pub fn describe(&self) -> String {
        match self {
            Self::Any => String::new(),
            Self::Positive => "must be finite and > 0".into(),
            Self::NonNegative => "must be finite and >= 0".into(),
            Self::UpTo(max) => format!("must be in (0, {}]", bound(*max)),
            Self::AtMost(max) => format!("must be in [0, {}]", bound(*max)),
            Self::AtMostParam(name) => format!("must be in [0, params.{name}]"),
            Self::Fraction => "must be in [0, 1]".into(),
            Self::PositiveRange => "low <= high, both finite, low > 0".into(),
            Self::ParamRange => "low <= high, both valid values of the parameter".into(),
        }
    }

    /// Check `value` of the field `key` against the rule.
    pub fn check(&self, key: &str, value: Value) -> Result<(), ModelError> {
        let range = |r: &UniformRange| -> Result<(), ModelError> {
            for v in [r.low, r.high] {
                if !v.is_finite() {
                    return Err(ModelError::option(key, v, "range ends must be finite"));
                }
            }
            if r.low > r.high {
                return Err(ModelError::option(key, r.low, &format!("low must be <= high = {}", r.high)));
            }
            Ok(())
        };
        match (self, value) {
            (
                Self::Positive
                | Self::NonNegative
                | Self::UpTo(_)
                | Self::AtMost(_)
                | Self::AtMostParam(_)
                | Self::Fraction,
                Value::Real(v),
            ) => {
                let ok = v.is_finite()
                    && match self {
                        Self::Positive => v > 0.0,
                        Self::NonNegative | Self::AtMostParam(_) => v >= 0.0,
                        Self::UpTo(max) => v > 0.0 && v <= *max,
                        Self::AtMost(max) => (0.0..=*max).contains(&v),
                        Self::Fraction => (0.0..=1.0).contains(&v),
                        _ => unreachable!(),
                    };
                if ok {
                    Ok(())
                } else {
                    Err(ModelError::option(key, v, &self.describe()))
                }
            }
            (Self::PositiveRange, Value::Range(r)) => {
                range(&r)?;
                if r.low <= 0.0 {
                    return Err(ModelError::option(key, r.low, "must be > 0"));
                }
                Ok(())
            }
            (Self::ParamRange, Value::OptionalRange(r)) => r.as_ref().map_or(Ok(()), range),
            (Self::Any, _) => Ok(()),
            (rule, value) => {
                Err(ModelError::option_text(key, &format!("{value:?}"), &format!("{rule:?} misapplied")))
            }
        }
    }
}

/// An upper bound as the rules write it: π and π/2 by name, large ones as `1e6`.
fn bound(max: Real) -> String {
    if max == std::f64::consts::PI {
        "π".into()
    } else if max == std::f64::consts::FRAC_PI_2 {
        "π/2".into()
    } else if max.abs() >= 1e4 {
        format!("{max:e}")
    } else {
        format!("{max}")
    }
}

/// One row of a config table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    /// The field's name in its struct (and the key in its Python dict).
    pub name: &'static str,
    /// The kind of its value.
    pub kind: Kind,
    /// Its SI unit ("" for numbers without one and switches).
    pub unit: &'static str,
    /// What its value must satisfy.
    pub rule: Rule,
    /// What it means: its doc comment.
    pub doc: &'static str,
}

/// A struct of config fields declared with [`config_struct!`]: its table, and by-name access.
pub trait Group: Default {
    /// Its fields, in declaration order.
    const FIELDS: &'static [Field];
    /// The value of field `name`, or `None` if it has none of that name.
    fn get(&self, name: &str) -> Option<Value>;
    /// Set field `name` to `value` (not yet validated). `Ok(false)`: no field of that name;
    /// a value of the wrong kind is an error naming `key`.
    fn set(&mut self, key: &str, name: &str, value: Value) -> Result<bool, ModelError>;
    /// Check every field against its rule; errors name the field `prefix.name`.
    fn check(&self, prefix: &str) -> Result<(), ModelError> {
        for f in Self::FIELDS {
            let value = self.get(f.name).expect("every field of the table has a value");
            let key = if prefix.is_empty() { f.name.to_owned() } else { format!("{prefix}.{}", f.name) };
            f.rule.check(&key, value)?;
        }
        Ok(())
    }
}

/// A value of the wrong kind for field `key`.
pub(crate) fn wrong_kind(key: &str, expected: Kind, got: Value) -> ModelError {
    ModelError::option_text(key, &format!("{got:?}"), &format!("must be {}", expected.name()))
}

/// Declare a config struct and its table in one place: each field with its doc comment, type,
/// default, unit and rule (`name: Type = default, "unit", Rule::…;`). Fields in an optional
/// trailing `parts { … }` block (`name: Type = default;`) are plain struct fields outside the
/// table (nested structs, the parameters, the track). Generates the struct (each field's docs
/// followed by its default and unit), `Default`, and [`Group`].
#[macro_export]
macro_rules! config_struct {
    (
        $(#[$meta:meta])*
        pub struct $ty:ident {
            $( $(#[doc = $doc:literal])+ $field:ident : $fty:ty = $default:expr, $unit:literal, $rule:expr; )*
            $( parts { $( $(#[doc = $pdoc:literal])+ $part:ident : $pty:ty = $pdefault:expr; )* } )?
        }
    ) => {
        $(#[$meta])*
        pub struct $ty {
            $(
                $(#[doc = $doc])+
                #[doc = concat!("\n\nDefault: `", stringify!($default), "` ", $unit, ".")]
                pub $field: $fty,
            )*
            $($( $(#[doc = $pdoc])+ pub $part: $pty, )*)?
        }

        impl Default for $ty {
            fn default() -> Self {
                Self { $( $field: $default, )* $($( $part: $pdefault, )*)? }
            }
        }

        impl $crate::env::schema::Group for $ty {
            const FIELDS: &'static [$crate::env::schema::Field] = &[$(
                $crate::env::schema::Field {
                    name: stringify!($field),
                    kind: <$fty as $crate::env::schema::FieldType>::KIND,
                    unit: $unit,
                    rule: $rule,
                    doc: concat!($($doc),+),
                },
            )*];

            fn get(&self, name: &str) -> Option<$crate::env::schema::Value> {
                match name {
                    $( stringify!($field) => Some($crate::env::schema::FieldType::into_value(self.$field)), )*
                    _ => None,
                }
            }

            fn set(
                &mut self,
                key: &str,
                name: &str,
                value: $crate::env::schema::Value,
            ) -> Result<bool, $crate::ModelError> {
                match name {
                    $( stringify!($field) => {
                        self.$field = <$fty as $crate::env::schema::FieldType>::from_value(value).ok_or_else(|| {
                            $crate::env::schema::wrong_kind(
                                key,
                                <$fty as $crate::env::schema::FieldType>::KIND,
                                value,
                            )
                        })?;
                        Ok(true)
                    } )*
                    _ => Ok(false),
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    // A fixture table: what adding a field to the config takes (one row with its doc line).
    config_struct! {
        /// A fixture group.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Fixture {
            /// A positive length.
            length: Real = 0.5, "m", Rule::Positive;
            /// A new switch, added in one line.
            new_switch: bool = true, "", Rule::Any;
            /// An optional interval.
            spread: Option<UniformRange> = None, "m", Rule::ParamRange;
        }
    }

    #[test]
    fn a_table_row_gives_the_field_its_schema_access_and_check() {
        let names: Vec<_> = Fixture::FIELDS.iter().map(|f| f.name).collect();
        assert_eq!(names, ["length", "new_switch", "spread"]);
        assert_eq!(Fixture::FIELDS[1].kind, Kind::Bool);
        assert_eq!(Fixture::FIELDS[0].unit, "m");
        assert_eq!(Fixture::FIELDS[1].doc.trim(), "A new switch, added in one line.");
        let mut f = Fixture::default();
        assert_eq!(f.get("new_switch"), Some(Value::Bool(true)));
        assert!(f.set("fixture.new_switch", "new_switch", Value::Bool(false)).unwrap());
        assert!(!f.new_switch);
        assert!(!f.set("fixture.nope", "nope", Value::Bool(false)).unwrap());
        let e = f.set("fixture.length", "length", Value::Bool(false)).unwrap_err();
        assert!(matches!(e, ModelError::InvalidChoice { ref name, .. } if name == "fixture.length"), "{e}");
        f.set("fixture.spread", "spread", Value::Range(UniformRange::new(1.0, 2.0))).unwrap();
        assert_eq!(f.spread, Some(UniformRange::new(1.0, 2.0)));
        assert!(f.check("fixture").is_ok());
        f.length = -1.0;
        let e = f.check("fixture").unwrap_err();
        assert!(
            matches!(e, ModelError::InvalidOption { ref name, value, .. } if name == "fixture.length" && value == -1.0)
        );
        f.length = 1.0;
        f.spread = Some(UniformRange::new(2.0, 1.0));
        assert!(
            matches!(f.check("fixture"), Err(ModelError::InvalidOption { name, .. }) if name == "fixture.spread")
        );
    }

    #[test]
    fn rules_reject_what_they_say() {
        let ok = |r: Rule, v: Real| r.check("x", Value::Real(v)).is_ok();
        assert!(ok(Rule::Positive, 1.0) && !ok(Rule::Positive, 0.0) && !ok(Rule::Positive, Real::INFINITY));
        assert!(
            ok(Rule::NonNegative, 0.0)
                && !ok(Rule::NonNegative, -1e-300)
                && !ok(Rule::NonNegative, Real::NAN)
        );
        assert!(ok(Rule::UpTo(2.0), 2.0) && !ok(Rule::UpTo(2.0), 2.0001) && !ok(Rule::UpTo(2.0), 0.0));
        assert!(ok(Rule::AtMost(2.0), 0.0) && ok(Rule::AtMost(2.0), 2.0) && !ok(Rule::AtMost(2.0), 2.0001));
        assert!(!ok(Rule::AtMost(2.0), -1e-300) && !ok(Rule::AtMost(Real::INFINITY), Real::INFINITY));
        // The parameter's bound is `EnvConfig::validate`'s: the rule itself checks >= 0 only.
        let param = Rule::AtMostParam("motor_max_freq_hz");
        assert!(ok(param, 0.0) && ok(param, 1e9) && !ok(param, -1.0) && !ok(param, Real::NAN));
        assert!(ok(Rule::Fraction, 0.0) && ok(Rule::Fraction, 1.0) && !ok(Rule::Fraction, 1.01));
        assert!(!ok(Rule::Fraction, -0.0001) && !ok(Rule::Fraction, Real::NAN));
        let range = |lo, hi| Rule::PositiveRange.check("r", Value::Range(UniformRange::new(lo, hi))).is_ok();
        assert!(range(0.5, 1.0) && !range(0.0, 1.0) && !range(1.0, 0.5) && !range(0.5, Real::NAN));
    }

    #[test]
    fn bounds_are_written_into_the_rule_and_the_error() {
        assert_eq!(Rule::UpTo(std::f64::consts::PI).describe(), "must be in (0, π]");
        assert_eq!(Rule::AtMost(std::f64::consts::PI).describe(), "must be in [0, π]");
        assert_eq!(Rule::UpTo(std::f64::consts::FRAC_PI_2).describe(), "must be in (0, π/2]");
        assert_eq!(Rule::AtMost(0.5).describe(), "must be in [0, 0.5]");
        assert_eq!(Rule::AtMost(1e6).describe(), "must be in [0, 1e6]");
        assert_eq!(Rule::UpTo(2e-3).describe(), "must be in (0, 0.002]");
        assert_eq!(
            Rule::AtMostParam("motor_max_freq_hz").describe(),
            "must be in [0, params.motor_max_freq_hz]"
        );
        let e = Rule::AtMost(0.5).check("reset_clearance", Value::Real(1e6)).unwrap_err();
        assert_eq!(e.to_string(), "invalid option `reset_clearance` = 1000000: must be in [0, 0.5]");
    }
}
