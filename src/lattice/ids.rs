//! Typed indices into the lattice's struct-of-arrays storage.
//!
//! Every index is a `u32` newtype so that a particle index can never be used
//! where a contact index is expected.

macro_rules! typed_index {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub u32);

        impl $name {
            /// The index as a `usize`, for slicing.
            #[inline]
            pub fn idx(self) -> usize {
                self.0 as usize
            }

            /// Builds the index from a `usize`.
            ///
            /// # Panics
            /// If `i` does not fit in a `u32` (over 4 billion entries).
            #[inline]
            pub fn from_usize(i: usize) -> Self {
                Self(u32::try_from(i).expect("index exceeds u32"))
            }
        }
    };
}

typed_index!(
    /// Index of a particle (disc).
    ParticleId
);
typed_index!(
    /// Index of a contact (a pair of neighbouring discs joined by springs).
    ContactId
);
typed_index!(
    /// Index of a contact pair (an apex particle and two of its contacts
    /// that bound one lattice triangle).
    PairId
);
