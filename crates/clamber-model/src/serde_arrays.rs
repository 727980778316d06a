//! Serde helpers: fixed-length arrays that accept both `[a, b]` and RON's tuple form `(a, b)`.
//!
//! serde's own `[T; N]` impl asks for a tuple, which RON writes only as `( )`; users write lists in `[ ]`,
//! as docs/formats.md does. These helpers read either and check the length, naming it in the error.

use serde::Deserializer;
use serde::de::{Deserialize, Error, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;

struct ArrayVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for ArrayVisitor<T, N> {
    type Value = [T; N];
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a list of {N} values")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
        let mut items = Vec::with_capacity(N);
        while let Some(x) = seq.next_element()? {
            if items.len() == N {
                return Err(A::Error::custom(format!("expected a list of {N} values, got more")));
            }
            items.push(x);
        }
        let got = items.len();
        items.try_into().map_err(|_| A::Error::custom(format!("expected a list of {N} values, got {got}")))
    }
}

/// Deserialises `[T; N]` from a list or a tuple.
pub fn array<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(d: D) -> Result<[T; N], D::Error> {
    d.deserialize_any(ArrayVisitor::<T, N>(PhantomData))
}

struct OptionVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for OptionVisitor<T, N> {
    type Value = Option<[T; N]>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "nothing or a list of {N} values")
    }
    fn visit_none<E: Error>(self) -> Result<Self::Value, E> {
        Ok(None)
    }
    fn visit_unit<E: Error>(self) -> Result<Self::Value, E> {
        Ok(None)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        array(d).map(Some)
    }
}

/// Deserialises `Option<[T; N]>` from null/None or a list or tuple.
pub fn option_array<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(
    d: D,
) -> Result<Option<[T; N]>, D::Error> {
    d.deserialize_option(OptionVisitor::<T, N>(PhantomData))
}
