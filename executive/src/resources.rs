//! Shared resources handed to leaves: a type map filled when the tree is built.

use std::any::{Any, TypeId};
use std::collections::HashMap;

/// A type map of shared resources (a Zenoh session, the robot's key names, …) that leaves
/// read with [`LeafContext::resource`](crate::LeafContext::resource).
///
/// ```
/// let resources = executive::Resources::new().with(String::from("cosero"));
/// assert_eq!(resources.get::<String>().map(String::as_str), Some("cosero"));
/// ```
#[derive(Default)]
pub struct Resources {
    items: HashMap<TypeId, (&'static str, Box<dyn Any + Send + Sync>)>,
}

impl std::fmt::Debug for Resources {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut names: Vec<&str> = self.items.values().map(|(n, _)| *n).collect();
        names.sort_unstable();
        f.debug_struct("Resources").field("types", &names).finish()
    }
}

impl Resources {
    /// No resources.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) the resource of type `T`.
    pub fn with<T: Any + Send + Sync>(mut self, value: T) -> Self {
        self.insert(value);
        self
    }

    /// Adds (or replaces) the resource of type `T`.
    pub fn insert<T: Any + Send + Sync>(&mut self, value: T) {
        self.items.insert(
            TypeId::of::<T>(),
            (std::any::type_name::<T>(), Box::new(value)),
        );
    }

    /// The resource of type `T`, if one was supplied.
    pub fn get<T: Any + Send + Sync>(&self) -> Option<&T> {
        self.items
            .get(&TypeId::of::<T>())
            .and_then(|(_, b)| b.downcast_ref::<T>())
    }
}
