//! JSON Schemas (draft 2020-12) derived from the serde types of every
//! message a log or a live view carries, so a viewer that knows nothing of
//! `hri` (Foxglove's Plot and Raw Message panels, the `mcap` tools, a
//! validator) sees each field. Derived rather than written by hand so a
//! schema cannot drift from the type it describes.

use schemars::JsonSchema;
use schemars::generate::SchemaSettings;
use serde_json::{Value, json};

/// The JSON Schema dialect of every schema here.
pub const DIALECT: &str = "https://json-schema.org/draft/2020-12/schema";

/// The schema of `T`'s JSON as serde reads it, titled `name` (the MCAP
/// schema name, e.g. `hri.Tracks`). Sub-schemas are inlined, not put in
/// `$defs`: viewers that list a message's fields do not all follow `$ref`.
pub fn of<T: JsonSchema>(name: &str) -> Value {
    let settings = SchemaSettings::draft2020_12().with(|s| s.inline_subschemas = true);
    let mut v = settings
        .into_generator()
        .into_root_schema_for::<T>()
        .to_value();
    if let Value::Object(m) = &mut v {
        // The type's doc comment stays as the description; the title is
        // the name a reader looks the schema up by.
        m.insert("$schema".into(), json!(DIALECT));
        m.insert("title".into(), json!(name));
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A type with a nested struct, an optional field and a tagged enum.
    #[derive(serde::Deserialize, JsonSchema)]
    #[allow(dead_code)]
    struct Outer {
        inner: Inner,
        #[serde(default)]
        maybe: Option<String>,
    }

    #[derive(serde::Deserialize, JsonSchema)]
    #[allow(dead_code)]
    struct Inner {
        x: f64,
    }

    #[test]
    fn nested_types_are_inlined_and_titled() {
        let s = of::<Outer>("hri.Outer");
        assert_eq!(s["title"], "hri.Outer");
        assert_eq!(s["$schema"], DIALECT);
        assert!(s.get("$defs").is_none(), "{s}");
        assert_eq!(
            s["properties"]["inner"]["properties"]["x"]["type"],
            "number"
        );
        let required: Vec<&str> = s["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(required, ["inner"]);
    }
}
