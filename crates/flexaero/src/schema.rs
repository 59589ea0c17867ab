//! The case-file reference printed by `flexaero schema`, generated from the doc comments of
//! the case types and of every registered study's settings (through their JSON schemas), so
//! it cannot drift from the parsers.

use std::fmt::Write as _;

use serde_json::Value;

use crate::case::Case;
use crate::study::Registry;

/// The JSON schema of the case file, with `[study]` one of the registered studies' settings
/// (`oneOf`, each with its `kind`).
pub fn case_json_schema(registry: &Registry) -> Value {
    let mut schema = serde_json::to_value(schemars::schema_for!(Case)).unwrap_or(Value::Null);
    let studies: Vec<Value> = registry
        .studies()
        .map(|s| {
            let mut settings = serde_json::to_value(s.settings_schema()).unwrap_or(Value::Null);
            if let Some(obj) = settings.as_object_mut() {
                obj.remove("$schema");
                obj.insert("description".into(), Value::from(s.summary()));
                let props = obj
                    .entry("properties")
                    .or_insert_with(|| Value::Object(Default::default()));
                if let Some(p) = props.as_object_mut() {
                    p.insert("kind".into(), serde_json::json!({ "const": s.kind() }));
                }
                let required = obj
                    .entry("required")
                    .or_insert_with(|| Value::Array(Vec::new()));
                if let Some(r) = required.as_array_mut() {
                    r.push(Value::from("kind"));
                }
            }
            settings
        })
        .collect();
    if let Some(p) = schema
        .get_mut("properties")
        .and_then(|p| p.get_mut("study"))
    {
        *p = serde_json::json!({
            "description": "The study to run, by its kind (absent: one static analysis).",
            "oneOf": studies
        });
    }
    schema
}

/// The case reference as plain text: every table and key, its type, default and description;
/// then, for every registered study, the keys of its `[study]` table.
pub fn case_reference(registry: &Registry) -> String {
    let schema = serde_json::to_value(schemars::schema_for!(Case)).unwrap_or(Value::Null);
    let defs = schema.get("$defs").cloned().unwrap_or(Value::Null);
    let mut out = String::from(
        "flexaero case file reference (TOML). Unknown keys are errors; keys with units carry \
         them in their names.\n",
    );
    render_object(&mut out, "", &schema, &defs);
    for study in registry.studies() {
        let settings = serde_json::to_value(study.settings_schema()).unwrap_or(Value::Null);
        let defs = settings.get("$defs").cloned().unwrap_or(Value::Null);
        let _ = writeln!(
            out,
            "\n[study] kind = \"{}\"\n  {}",
            study.kind(),
            study.summary()
        );
        render_keys(&mut out, "study", &settings, &defs);
    }
    out
}

fn resolve<'a>(v: &'a Value, defs: &'a Value) -> &'a Value {
    if let Some(r) = v.get("$ref").and_then(Value::as_str) {
        let name = r.rsplit('/').next().unwrap_or_default();
        return defs.get(name).unwrap_or(v);
    }
    for key in ["allOf", "anyOf", "oneOf"] {
        if let Some(list) = v.get(key).and_then(Value::as_array)
            && let Some(first) = list
                .iter()
                .find(|x| x.get("type") != Some(&Value::from("null")))
            && list.len() <= 2
            && first.get("$ref").is_some()
        {
            return resolve(first, defs);
        }
    }
    v
}

fn type_name(v: &Value, defs: &Value) -> String {
    let r = resolve(v, defs);
    if let Some(variants) = r.get("oneOf").and_then(Value::as_array) {
        let names: Vec<String> = variants
            .iter()
            .map(|x| {
                if let Some(c) = x
                    .get("const")
                    .or_else(|| x.get("enum").and_then(|e| e.get(0)))
                {
                    c.to_string()
                } else if let Some(props) = x.get("properties").and_then(Value::as_object) {
                    let key = props.keys().next().cloned().unwrap_or_default();
                    format!("{{ {key} = … }}")
                } else {
                    "…".into()
                }
            })
            .collect();
        return names.join(" | ");
    }
    if let Some(e) = r.get("enum").and_then(Value::as_array) {
        return e
            .iter()
            .map(Value::to_string)
            .collect::<Vec<_>>()
            .join(" | ");
    }
    match r.get("type") {
        Some(Value::String(t)) if t == "array" => {
            let item = r
                .get("items")
                .map(|i| type_name(i, defs))
                .unwrap_or_default();
            format!("array of {item}")
        }
        Some(Value::String(t)) => t.clone(),
        Some(Value::Array(ts)) => ts
            .iter()
            .filter_map(Value::as_str)
            .filter(|t| *t != "null")
            .collect::<Vec<_>>()
            .join(" | "),
        _ => "value".into(),
    }
}

fn render_object(out: &mut String, path: &str, v: &Value, defs: &Value) {
    let r = resolve(v, defs);
    if r.get("properties").and_then(Value::as_object).is_none() {
        return;
    }
    if !path.is_empty() {
        let _ = writeln!(out, "\n[{path}]");
        if let Some(d) = r.get("description").and_then(Value::as_str) {
            let _ = writeln!(out, "  {}", d.replace('\n', " "));
        }
    }
    render_keys(out, path, v, defs);
}

/// The keys of a table (without its heading), then its sub-tables.
fn render_keys(out: &mut String, path: &str, v: &Value, defs: &Value) {
    let r = resolve(v, defs);
    let Some(props) = r.get("properties").and_then(Value::as_object) else {
        return;
    };
    let required: Vec<&str> = r
        .get("required")
        .and_then(Value::as_array)
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let mut nested = Vec::new();
    for (key, prop) in props {
        let target = resolve(prop, defs);
        let is_table = target.get("properties").is_some();
        let is_table_array = target.get("type") == Some(&Value::from("array"))
            && prop
                .get("items")
                .map(|i| resolve(i, defs).get("properties").is_some())
                .unwrap_or(false);
        let child = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        if is_table || is_table_array {
            nested.push((child, prop.clone(), is_table_array));
            continue;
        }
        let description = prop
            .get("description")
            .or_else(|| target.get("description"))
            .and_then(Value::as_str)
            .unwrap_or("")
            .replace('\n', " ");
        let default = prop
            .get("default")
            .map(|d| format!(" (default {d})"))
            .unwrap_or_default();
        let need = if required.contains(&key.as_str()) {
            " (required)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  {key}: {}{need}{default}\n      {description}",
            type_name(prop, defs)
        );
    }
    for (child, prop, is_array) in nested {
        if is_array {
            let item = prop.get("items").cloned().unwrap_or(Value::Null);
            let _ = writeln!(
                out,
                "\n[[{child}]]  (repeat for each entry)\n  {}",
                prop.get("description")
                    .and_then(Value::as_str)
                    .unwrap_or("")
                    .replace('\n', " ")
            );
            render_object(out, &child, &item, defs);
        } else {
            render_object(out, &child, &prop, defs);
        }
    }
}
