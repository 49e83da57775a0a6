//! Numbers that survive a trip through JSON bit for bit, for the partial reports of
//! `run --partition` (`report::partial`): a merge rebuilds the report from them and must
//! get the single run's bytes. serde_json writes a finite `f64` in its shortest form that
//! reads back to the same bits, and reads it back exactly (feature `float_roundtrip`); it
//! has no infinity, so a non-finite number is written as the string `"inf"`, `"-inf"` or
//! `"NaN"` instead of serde_json's lossy `null`.
//!
//! Used as `#[serde(with = "crate::exact")]` on an `f64`, and with the submodules on the
//! containers of them the results hold.

use serde::de::{self, Deserializer, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

/// An `f64` as [`crate::exact`] writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exact(pub f64);

impl Serialize for Exact {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let x = self.0;
        if x.is_finite() {
            s.serialize_f64(x)
        } else if x.is_nan() {
            s.serialize_str("NaN")
        } else if x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

impl<'de> Deserialize<'de> for Exact {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Exact, D::Error> {
        struct Number;
        impl Visitor<'_> for Number {
            type Value = Exact;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, or \"inf\", \"-inf\" or \"NaN\"")
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> Result<Exact, E> {
                Ok(Exact(x))
            }
            // Integers in the text (`0`, `-3`): serde_json hands them over as integers.
            fn visit_u64<E: de::Error>(self, x: u64) -> Result<Exact, E> {
                Ok(Exact(x as f64))
            }
            fn visit_i64<E: de::Error>(self, x: i64) -> Result<Exact, E> {
                Ok(Exact(x as f64))
            }
            fn visit_str<E: de::Error>(self, text: &str) -> Result<Exact, E> {
                match text {
                    "inf" => Ok(Exact(f64::INFINITY)),
                    "-inf" => Ok(Exact(f64::NEG_INFINITY)),
                    "NaN" => Ok(Exact(f64::NAN)),
                    _ => Err(E::invalid_value(de::Unexpected::Str(text), &self)),
                }
            }
        }
        d.deserialize_any(Number)
    }
}

/// One `f64`.
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    Exact(*x).serialize(s)
}

/// One `f64`.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Exact::deserialize(d).map(|e| e.0)
}

/// A `Vec<f64>`.
pub mod vec {
    use super::Exact;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|&x| Exact(x)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let v: Vec<Exact> = Vec::deserialize(d)?;
        Ok(v.into_iter().map(|e| e.0).collect())
    }
}

/// A `Vec<Option<f64>>` (`null` for `None`).
pub mod vec_option {
    use super::Exact;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[Option<f64>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.map(Exact)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Option<f64>>, D::Error> {
        let v: Vec<Option<Exact>> = Vec::deserialize(d)?;
        Ok(v.into_iter().map(|e| e.map(|e| e.0)).collect())
    }
}

/// A `Vec<Vec<f64>>`.
pub mod vec_vec {
    use super::Exact;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[Vec<f64>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(
            v.iter()
                .map(|row| row.iter().map(|&x| Exact(x)).collect::<Vec<_>>()),
        )
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
        let v: Vec<Vec<Exact>> = Vec::deserialize(d)?;
        Ok(v.into_iter()
            .map(|row| row.into_iter().map(|e| e.0).collect())
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::Exact;

    #[test]
    fn every_kind_of_number_comes_back_with_its_bits() {
        let hard = [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            -2.5e-308,
            f64::MIN_POSITIVE / 3.0,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::INFINITY,
            f64::NEG_INFINITY,
            9_007_199_254_740_993.0,
            123_456_789.123_456_78,
        ];
        for x in hard {
            let text = serde_json::to_string(&Exact(x)).expect("a number serializes");
            let back: Exact = serde_json::from_str(&text).expect("it reads back");
            assert_eq!(back.0.to_bits(), x.to_bits(), "{x:e} as {text}");
        }
        let nan: Exact = serde_json::from_str(&serde_json::to_string(&Exact(f64::NAN)).unwrap())
            .expect("NaN reads back");
        assert!(nan.0.is_nan());
        assert!(serde_json::from_str::<Exact>("\"infinity\"").is_err());
        assert_eq!(serde_json::from_str::<Exact>("3").unwrap().0, 3.0);
    }

    #[test]
    fn many_random_bit_patterns_come_back() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..20_000 {
            // xorshift64: any bit pattern, subnormals and huge exponents included
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = f64::from_bits(state);
            if x.is_nan() {
                continue;
            }
            let text = serde_json::to_string(&Exact(x)).unwrap();
            let back: Exact = serde_json::from_str(&text).unwrap();
            assert_eq!(back.0.to_bits(), x.to_bits(), "{text}");
        }
    }
}
