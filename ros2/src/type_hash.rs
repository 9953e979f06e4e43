//! ROS 2 type hashes (`RIHS01_<sha256>`, REP-2011): rmw_zenoh puts the hash
//! in every data key and liveliness token, so a subscriber only matches a
//! publisher of the same type *description*. The hash is SHA-256 over the
//! JSON of the type description and every type it references (sorted by
//! name), written with `", "` and `": "` separators and without default
//! values, exactly as `rosidl_generator_type_description` writes it.

use sha2::{Digest, Sha256};

/// A field's type as the type description numbers it
/// (`type_description_interfaces/msg/FieldType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldType {
    /// `int32`.
    Int32,
    /// `uint32`.
    Uint32,
    /// `float64`.
    Float64,
    /// `string`.
    String,
    /// `string[]`.
    StringSeq,
    /// Another message, by its full name (`pkg/msg/Name`).
    Nested(&'static str),
    /// `pkg/Name[]`.
    NestedSeq(&'static str),
}

impl FieldType {
    fn id(self) -> u8 {
        match self {
            FieldType::Nested(_) => 1,
            FieldType::Int32 => 6,
            FieldType::Uint32 => 7,
            FieldType::Float64 => 11,
            FieldType::String => 17,
            FieldType::NestedSeq(_) => 145,
            FieldType::StringSeq => 161,
        }
    }

    fn nested(self) -> Option<&'static str> {
        match self {
            FieldType::Nested(n) | FieldType::NestedSeq(n) => Some(n),
            _ => None,
        }
    }
}

/// One message type: its full name and fields in declaration order
/// (constants are not part of the description).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TypeDescription {
    /// `pkg/msg/Name`.
    pub name: &'static str,
    /// `(field name, type)`.
    pub fields: &'static [(&'static str, FieldType)],
}

impl TypeDescription {
    /// The DDS name rmw_zenoh uses in keys: `pkg::msg::dds_::Name_`.
    pub fn dds_name(&self) -> String {
        let mut parts = self.name.splitn(3, '/');
        let (pkg, kind, name) = (
            parts.next().unwrap_or_default(),
            parts.next().unwrap_or_default(),
            parts.next().unwrap_or_default(),
        );
        format!("{pkg}::{kind}::dds_::{name}_")
    }

    fn json(&self) -> String {
        let fields: Vec<String> = self
            .fields
            .iter()
            .map(|(name, t)| {
                format!(
                    "{{\"name\": \"{name}\", \"type\": {{\"type_id\": {}, \"capacity\": 0, \
                     \"string_capacity\": 0, \"nested_type_name\": \"{}\"}}}}",
                    t.id(),
                    t.nested().unwrap_or_default()
                )
            })
            .collect();
        format!(
            "{{\"type_name\": \"{}\", \"fields\": [{}]}}",
            self.name,
            fields.join(", ")
        )
    }
}

/// A referenced type was not in the table given to [`type_hash`].
#[derive(Debug, thiserror::Error)]
#[error("{user} references {missing}, which has no type description here")]
pub struct MissingType {
    /// The type that references it.
    pub user: &'static str,
    /// The type not found.
    pub missing: &'static str,
}

/// `RIHS01_<64 hex>` of `ty`, its references looked up in `known`.
pub fn type_hash(ty: &TypeDescription, known: &[TypeDescription]) -> Result<String, MissingType> {
    let mut refs: Vec<&TypeDescription> = Vec::new();
    let mut queue: Vec<(&'static str, &'static str)> = ty
        .fields
        .iter()
        .filter_map(|(_, t)| t.nested().map(|n| (ty.name, n)))
        .collect();
    while let Some((user, name)) = queue.pop() {
        if refs.iter().any(|r| r.name == name) {
            continue;
        }
        let r = known.iter().find(|k| k.name == name).ok_or(MissingType {
            user,
            missing: name,
        })?;
        queue.extend(
            r.fields
                .iter()
                .filter_map(|(_, t)| t.nested().map(|n| (r.name, n))),
        );
        refs.push(r);
    }
    refs.sort_by_key(|r| r.name);
    let referenced: Vec<String> = refs.iter().map(|r| r.json()).collect();
    let text = format!(
        "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
        ty.json(),
        referenced.join(", ")
    );
    let digest = Sha256::digest(text.as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    Ok(format!("RIHS01_{hex}"))
}
