//! Type identity of ROS 2 messages: the type description (`type_description_interfaces`) and
//! the REP-2011 type hash computed from it.
//!
//! A message's description lists its fields in declaration order, each with a field type id
//! (`type_description_interfaces/msg/FieldType`), a capacity for fixed arrays and bounded
//! sequences, a string capacity for bounded strings and the nested type's name; the full
//! description adds every type it refers to, directly or not, sorted by name. The `RIHS01`
//! hash is the SHA-256 of that description as JSON without default values, written as
//! `rosidl_generator_type_description` writes it (`json.dumps` with `", "` and `": "` as
//! separators, keys in declaration order).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use sha2::{Digest, Sha256};

/// Field type id of a nested message (`FIELD_TYPE_NESTED_TYPE`).
pub const FIELD_TYPE_NESTED: u8 = 1;
/// Added to an element's type id for a fixed-size array (`…_ARRAY`).
const ARRAY_OFFSET: u8 = 48;
/// Added to an element's type id for an unbounded sequence (`…_UNBOUNDED_SEQUENCE`).
const UNBOUNDED_SEQUENCE_OFFSET: u8 = 144;

/// The type of one field, as `type_description_interfaces/msg/FieldType` describes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldType {
    /// The field type id (`FIELD_TYPE_*`).
    pub type_id: u8,
    /// Length of a fixed array, bound of a bounded sequence, else 0.
    pub capacity: u64,
    /// Bound of a bounded string, else 0.
    pub string_capacity: u64,
    /// The nested message's type name (`geometry_msgs/msg/Pose`), empty for basic types.
    pub nested_type_name: &'static str,
}

impl FieldType {
    /// A basic (not nested) type with the given `FIELD_TYPE_*` id.
    pub const fn basic(type_id: u8) -> Self {
        FieldType {
            type_id,
            capacity: 0,
            string_capacity: 0,
            nested_type_name: "",
        }
    }

    /// A field holding one message of type `type_name`.
    pub const fn nested(type_name: &'static str) -> Self {
        FieldType {
            type_id: FIELD_TYPE_NESTED,
            capacity: 0,
            string_capacity: 0,
            nested_type_name: type_name,
        }
    }

    /// An unbounded sequence (`T[]`) of elements of this type.
    pub const fn unbounded_sequence(self) -> Self {
        FieldType {
            type_id: self.type_id + UNBOUNDED_SEQUENCE_OFFSET,
            ..self
        }
    }

    /// A fixed array (`T[N]`) of `len` elements of this type.
    pub const fn array(self, len: u64) -> Self {
        FieldType {
            type_id: self.type_id + ARRAY_OFFSET,
            capacity: len,
            ..self
        }
    }
}

/// One field of a message: its name as the `.msg` file spells it and its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldDescription {
    /// The field's name.
    pub name: &'static str,
    /// The field's type.
    pub field_type: FieldType,
}

/// The description of one message type without the types it refers to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IndividualTypeDescription {
    /// `package/msg/Name`.
    pub type_name: &'static str,
    /// The fields in declaration order.
    pub fields: Vec<FieldDescription>,
}

/// A message type's full description: its own and every type it refers to, by name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TypeDescription {
    /// The message type itself.
    pub type_description: IndividualTypeDescription,
    /// Every type it refers to, directly or through others, sorted by type name.
    pub referenced_type_descriptions: Vec<IndividualTypeDescription>,
}

/// The types a field refers to, by type name (filled by [`FieldKind::collect_referenced`]).
pub type ReferencedTypes = BTreeMap<&'static str, Vec<FieldDescription>>;

/// A Rust type that stands for a ROS 2 field type.
pub trait FieldKind {
    /// The field type.
    fn field_type() -> FieldType;
    /// Adds the message types this field type refers to (itself included, when it is one).
    fn collect_referenced(_out: &mut ReferencedTypes) {}
}

/// A ROS 2 message type: its name and its fields.
pub trait Message {
    /// `package/msg/Name`, as in the type description (`sensor_msgs/msg/Image`).
    const TYPE_NAME: &'static str;
    /// The fields in declaration order.
    fn fields() -> Vec<FieldDescription>;
    /// Adds every message type the fields refer to, directly or not.
    fn collect_field_types(out: &mut ReferencedTypes);

    /// The full type description: this type and every type it refers to.
    fn type_description() -> TypeDescription {
        let mut referenced = ReferencedTypes::new();
        Self::collect_field_types(&mut referenced);
        TypeDescription {
            type_description: IndividualTypeDescription {
                type_name: Self::TYPE_NAME,
                fields: Self::fields(),
            },
            referenced_type_descriptions: referenced
                .into_iter()
                .map(|(type_name, fields)| IndividualTypeDescription { type_name, fields })
                .collect(),
        }
    }

    /// The REP-2011 type hash, `RIHS01_` and 64 hex digits.
    fn type_hash() -> String {
        Self::type_description().type_hash()
    }

    /// The type name as DDS and rmw_zenoh spell it: `sensor_msgs::msg::dds_::Image_`.
    fn dds_type_name() -> String {
        dds_type_name(Self::TYPE_NAME)
    }
}

/// `package/msg/Name` as DDS spells it: `package::msg::dds_::Name_`.
pub fn dds_type_name(type_name: &str) -> String {
    match type_name.rsplit_once('/') {
        Some((namespace, name)) => format!("{}::dds_::{name}_", namespace.replace('/', "::")),
        None => format!("{type_name}_"),
    }
}

impl TypeDescription {
    /// The description as the JSON the hash is computed from (no default values).
    pub fn hashable_json(&self) -> String {
        let mut out = String::from("{\"type_description\": ");
        write_individual(&mut out, &self.type_description);
        out.push_str(", \"referenced_type_descriptions\": [");
        for (i, t) in self.referenced_type_descriptions.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            write_individual(&mut out, t);
        }
        out.push_str("]}");
        out
    }

    /// The REP-2011 type hash, `RIHS01_` and the SHA-256 of [`Self::hashable_json`] in hex.
    pub fn type_hash(&self) -> String {
        let digest = Sha256::digest(self.hashable_json().as_bytes());
        let mut out = String::from("RIHS01_");
        for byte in digest {
            // Writing to a String cannot fail.
            let _ = write!(out, "{byte:02x}");
        }
        out
    }
}

fn write_individual(out: &mut String, t: &IndividualTypeDescription) {
    // Type and field names are ASCII identifiers and slashes: nothing to escape.
    let _ = write!(out, "{{\"type_name\": \"{}\", \"fields\": [", t.type_name);
    for (i, f) in t.fields.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        let ft = &f.field_type;
        let _ = write!(
            out,
            "{{\"name\": \"{}\", \"type\": {{\"type_id\": {}, \"capacity\": {}, \
             \"string_capacity\": {}, \"nested_type_name\": \"{}\"}}}}",
            f.name, ft.type_id, ft.capacity, ft.string_capacity, ft.nested_type_name
        );
    }
    out.push_str("]}");
}

macro_rules! basic_field {
    ($($ty:ty => $id:expr),* $(,)?) => {
        $(impl FieldKind for $ty {
            fn field_type() -> FieldType {
                FieldType::basic($id)
            }
        })*
    };
}

basic_field! {
    i8 => 2, u8 => 3, i16 => 4, u16 => 5, i32 => 6, u32 => 7, i64 => 8, u64 => 9,
    f32 => 10, f64 => 11, bool => 15, String => 17,
}

impl<T: FieldKind> FieldKind for Vec<T> {
    fn field_type() -> FieldType {
        T::field_type().unbounded_sequence()
    }
    fn collect_referenced(out: &mut ReferencedTypes) {
        T::collect_referenced(out);
    }
}

impl<T: FieldKind, const N: usize> FieldKind for [T; N] {
    fn field_type() -> FieldType {
        T::field_type().array(N as u64)
    }
    fn collect_referenced(out: &mut ReferencedTypes) {
        T::collect_referenced(out);
    }
}

/// Declares a ROS 2 message struct (serde: CDR field order) and its [`Message`] and
/// [`FieldKind`] impls from one field list, so the layout and the description cannot drift.
macro_rules! ros_message {
    (
        $(#[$meta:meta])*
        $name:ident $(<$lt:lifetime>)? = $type_name:literal {
            $($(#[$fmeta:meta])* $field:ident : $ty:ty),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
        pub struct $name $(<$lt>)? {
            $($(#[$fmeta])* pub $field: $ty,)*
        }

        impl $(<$lt>)? $crate::type_description::Message for $name $(<$lt>)? {
            const TYPE_NAME: &'static str = $type_name;
            fn fields() -> Vec<$crate::type_description::FieldDescription> {
                vec![$($crate::type_description::FieldDescription {
                    name: stringify!($field).trim_start_matches("r#"),
                    field_type: <$ty as $crate::type_description::FieldKind>::field_type(),
                }),*]
            }
            fn collect_field_types(out: &mut $crate::type_description::ReferencedTypes) {
                $(<$ty as $crate::type_description::FieldKind>::collect_referenced(out);)*
                let _ = out;
            }
        }

        impl $(<$lt>)? $crate::type_description::FieldKind for $name $(<$lt>)? {
            fn field_type() -> $crate::type_description::FieldType {
                $crate::type_description::FieldType::nested($type_name)
            }
            fn collect_referenced(out: &mut $crate::type_description::ReferencedTypes) {
                use $crate::type_description::Message as _;
                if !out.contains_key($type_name) {
                    out.insert($type_name, Self::fields());
                    Self::collect_field_types(out);
                }
            }
        }
    };
}
pub(crate) use ros_message;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dds_names_follow_the_dds_convention() {
        assert_eq!(
            dds_type_name("sensor_msgs/msg/Image"),
            "sensor_msgs::msg::dds_::Image_"
        );
    }

    #[test]
    fn sequences_and_arrays_offset_the_element_id() {
        assert_eq!(<Vec<u8>>::field_type().type_id, 147);
        let k = <[f64; 9]>::field_type();
        assert_eq!((k.type_id, k.capacity), (59, 9));
    }
}
