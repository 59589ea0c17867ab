//! The `[study]` table: which study a case runs and that study's settings.
//!
//! The case schema does not know the studies: `kind` names one, and the rest of the table is
//! handed, as TOML, to the study the registry (`crate::study::Registry`) holds under that
//! kind, whose typed settings parse it strictly. Older case files spelled the two studies of
//! the first releases as top-level tables, `[optimisation]` and `[tailoring]`; they are read
//! as `[study] kind = "optimisation"` / `"tailoring"`.

use std::borrow::Cow;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The kind of the study a case without `[study]` runs.
pub const DEFAULT_STUDY: &str = "static";

/// `[study]`: the study's kind and its settings (every other key of the table).
#[derive(Debug, Clone)]
pub struct StudyTable {
    /// The study, e.g. "static", "sweep", "optimisation", "polar", "tailoring".
    pub kind: String,
    /// The study's settings, parsed by the study itself.
    pub settings: toml::Table,
    /// The table the settings were written in, for the keys of messages: "study", or an older
    /// spelling ("optimisation", "tailoring"). Not part of the value (equality ignores it).
    pub table: &'static str,
}

impl PartialEq for StudyTable {
    fn eq(&self, other: &Self) -> bool {
        self.kind == other.kind && self.settings == other.settings
    }
}

impl Default for StudyTable {
    /// One static aeroelastic analysis.
    fn default() -> Self {
        Self::of_kind(DEFAULT_STUDY)
    }
}

impl StudyTable {
    /// A study of `kind` with default settings.
    pub fn of_kind(kind: &str) -> Self {
        Self::new(kind, toml::Table::new())
    }

    /// A study of `kind` with `settings`.
    pub fn new(kind: &str, settings: toml::Table) -> Self {
        Self {
            kind: kind.to_string(),
            settings,
            table: "study",
        }
    }

    /// The settings as written in the older top-level table `table` (`[optimisation]`,
    /// `[tailoring]`).
    pub fn legacy(kind: &str, settings: toml::Table, table: &'static str) -> Self {
        Self {
            table,
            ..Self::new(kind, settings)
        }
    }

    /// The case key of setting `key`, as the case file spells it (`study.max_iterations`,
    /// or `optimisation.max_iterations` in an older file).
    pub fn key(&self, key: &str) -> String {
        format!("{}.{key}", self.table)
    }

    /// The table as TOML: `kind` first, then the settings.
    pub fn to_table(&self) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("kind".into(), toml::Value::String(self.kind.clone()));
        for (k, v) in &self.settings {
            t.insert(k.clone(), v.clone());
        }
        t
    }

    /// The table read from TOML: `kind` (a string) is required.
    pub fn from_table(mut table: toml::Table) -> Result<Self, String> {
        match table.remove("kind") {
            Some(toml::Value::String(kind)) if !kind.trim().is_empty() => {
                Ok(Self::new(&kind, table))
            }
            Some(other) => Err(format!(
                "[study] kind must be a study name such as \"static\", got {other}"
            )),
            None => Err(
                "[study] needs `kind`, the study to run (e.g. kind = \"static\"; `flexaero \
                 schema` lists them)"
                    .into(),
            ),
        }
    }
}

impl Serialize for StudyTable {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_table().serialize(s)
    }
}

impl<'de> Deserialize<'de> for StudyTable {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let table = toml::Table::deserialize(d)?;
        Self::from_table(table).map_err(serde::de::Error::custom)
    }
}

impl JsonSchema for StudyTable {
    fn schema_name() -> Cow<'static, str> {
        "StudyTable".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "type": "object",
            "description": "The study to run: `kind` and the study's own settings (the \
                            `[study] kind = …` sections of this reference). Absent: one static \
                            aeroelastic analysis.",
            "properties": {
                "kind": {
                    "type": "string",
                    "description": "The study, e.g. \"static\", \"sweep\", \"optimisation\", \
                                    \"polar\", \"tailoring\"."
                }
            },
            "required": ["kind"],
            "additionalProperties": true
        })
    }
}
