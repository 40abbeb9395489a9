//! Typed element handles and per-element containers.
//!
//! A handle is a `u32` index wrapped in a newtype so that a vertex index can
//! never be used where a face index is expected (geometry-central's
//! `Vertex`/`Face` handles, without the back-pointer to the mesh). Containers
//! such as [`VertexData`] are plain vectors indexed by the matching handle.

use serde::{Deserialize, Serialize};
use std::marker::PhantomData;
use std::ops::{Index, IndexMut};

/// Behaviour shared by every element handle.
pub trait ElementId: Copy + Eq + Ord + std::hash::Hash + std::fmt::Debug {
    /// Builds a handle from a position in its container.
    fn from_index(index: usize) -> Self;
    /// The position of this element in its container.
    fn index(self) -> usize;
}

macro_rules! element_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub u32);

        impl ElementId for $name {
            #[inline]
            fn from_index(index: usize) -> Self {
                debug_assert!(index < u32::MAX as usize);
                $name(index as u32)
            }
            #[inline]
            fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl $name {
            /// The position of this element in its container.
            #[inline]
            pub fn idx(self) -> usize {
                self.0 as usize
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}", self.0)
            }
        }
    };
}

element_id!(
    /// A vertex of a [`HalfedgeMesh`](super::HalfedgeMesh).
    VertexId
);
element_id!(
    /// A directed halfedge; interior halfedges belong to one face, boundary
    /// halfedges to none.
    HalfedgeId
);
element_id!(
    /// An undirected edge: a pair of twin halfedges.
    EdgeId
);
element_id!(
    /// A triangular face.
    FaceId
);

/// A vector of `T` indexed by the element handle `I`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ElementData<I, T> {
    values: Vec<T>,
    #[serde(skip)]
    marker: PhantomData<I>,
}

/// Per-vertex values.
pub type VertexData<T> = ElementData<VertexId, T>;
/// Per-halfedge values (also used for per-corner values: the corner of a
/// halfedge is the one at its tail vertex, inside its face).
pub type HalfedgeData<T> = ElementData<HalfedgeId, T>;
/// Per-edge values.
pub type EdgeData<T> = ElementData<EdgeId, T>;
/// Per-face values.
pub type FaceData<T> = ElementData<FaceId, T>;

impl<I: ElementId, T> ElementData<I, T> {
    /// Wraps a vector whose `i`-th entry belongs to element `i`.
    pub fn from_vec(values: Vec<T>) -> Self {
        ElementData { values, marker: PhantomData }
    }
    /// `count` copies of `value`.
    pub fn filled(count: usize, value: T) -> Self
    where
        T: Clone,
    {
        Self::from_vec(vec![value; count])
    }
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.values.len()
    }
    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    /// The values as a flat slice, in element order.
    pub fn as_slice(&self) -> &[T] {
        &self.values
    }
    /// The values as a mutable flat slice, in element order.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.values
    }
    /// Takes the underlying vector.
    pub fn into_vec(self) -> Vec<T> {
        self.values
    }
    /// `(handle, value)` pairs in element order.
    pub fn iter(&self) -> impl Iterator<Item = (I, &T)> + '_ {
        self.values.iter().enumerate().map(|(i, v)| (I::from_index(i), v))
    }
    /// Applies `f` to every value.
    pub fn map<U>(&self, f: impl FnMut(&T) -> U) -> ElementData<I, U> {
        ElementData::from_vec(self.values.iter().map(f).collect())
    }
}

impl<I: ElementId, T> Index<I> for ElementData<I, T> {
    type Output = T;
    #[inline]
    fn index(&self, id: I) -> &T {
        &self.values[id.index()]
    }
}

impl<I: ElementId, T> IndexMut<I> for ElementData<I, T> {
    #[inline]
    fn index_mut(&mut self, id: I) -> &mut T {
        &mut self.values[id.index()]
    }
}

/// Handles `0..count` of one element kind.
pub fn ids<I: ElementId>(count: usize) -> impl DoubleEndedIterator<Item = I> + ExactSizeIterator + Clone {
    (0..count).map(I::from_index)
}
