//! Fixed-length arrays in scenario files: `[x, y, z]` must have exactly three entries
//! (serde's own `[T; N]` accepts and drops extra entries in some tables).

use serde::de::{Deserializer, Error, IgnoredAny, SeqAccess, Visitor};
use serde::Deserialize;
use std::marker::PhantomData;

struct ArrayVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for ArrayVisitor<T, N> {
    type Value = [T; N];

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "an array of exactly {N} elements")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
        let mut v = Vec::with_capacity(N);
        while v.len() < N {
            match seq.next_element()? {
                Some(x) => v.push(x),
                None => break,
            }
        }
        let mut n = v.len();
        while seq.next_element::<IgnoredAny>()?.is_some() {
            n += 1;
        }
        if n != N {
            return Err(A::Error::invalid_length(n, &self));
        }
        v.try_into()
            .map_err(|v: Vec<T>| A::Error::invalid_length(v.len(), &self))
    }
}

/// Deserialises `[T; N]`, rejecting arrays of any other length (use with
/// `#[serde(deserialize_with = "exact::array")]`).
///
/// # Errors
/// "invalid length M, expected an array of exactly N elements".
pub fn array<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    d.deserialize_seq(ArrayVisitor::<T, N>(PhantomData))
}
