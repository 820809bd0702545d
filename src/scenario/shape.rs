//! Tables that must be TOML tables. serde reads a struct from an array too, field by field in
//! declaration order, so `run = [0.005, 10.0]` would silently set `dt` and `duration` and reset
//! the rest; these are refused here, before the typed pass.

use crate::error::Problem;

/// The scenario's keys whose values are read into structs (the plug-in tables `[friction]`
/// and `[output]` refuse arrays by themselves).
const TABLES: [&str; 3] = ["gel", "cylinders", "run"];

/// The first value that should be a table and is not, with its field named.
pub(super) fn check(table: &toml::Table) -> Result<(), Problem> {
    let not_table = |field: String, v: &toml::Value| Problem {
        field,
        message: format!("must be a table of named keys, got {} `{v}`", v.type_str()),
    };
    for key in TABLES {
        if let Some(v) = table.get(key) {
            if !v.is_table() {
                return Err(not_table(key.into(), v));
            }
        }
    }
    let list = table.get("cylinders").and_then(|c| c.get("list"));
    match list {
        None => {}
        Some(toml::Value::Array(items)) => {
            for (i, item) in items.iter().enumerate() {
                if !item.is_table() {
                    return Err(not_table(format!("cylinders.list[{i}]"), item));
                }
                if let Some(f) = item.get("friction").filter(|f| !f.is_table()) {
                    return Err(not_table(format!("cylinders.list[{i}].friction"), f));
                }
            }
        }
        Some(other) => {
            return Err(Problem {
                field: "cylinders.list".into(),
                message: format!(
                    "must be an array of tables ([[cylinders.list]] entries), got {} `{other}`",
                    other.type_str()
                ),
            })
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_for_tables_are_refused_with_their_field() {
        let field = |text: &str| check(&toml::from_str(text).unwrap()).err().map(|p| p.field);
        assert_eq!(field("run = [0.005, 10.0]"), Some("run".into()));
        assert_eq!(field("[cylinders]\nlist = [[50.0, 7.0]]"), Some("cylinders.list[0]".into()));
        assert_eq!(field("[cylinders]\nlist = 3"), Some("cylinders.list".into()));
        assert_eq!(
            field("[[cylinders.list]]\nx = 1.0\nfriction = [1]"),
            Some("cylinders.list[0].friction".into())
        );
        assert_eq!(field("[run]\ndt = 0.01\n[[cylinders.list]]\nx = 1.0"), None);
    }
}
