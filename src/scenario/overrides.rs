//! `--set KEY=VALUE` overrides applied to a parsed scenario table before the typed pass.

/// Sets the dotted `key` of `table` to `value`, parsed as a TOML value (bare words are strings).
pub fn apply_override(table: &mut toml::Table, item: &str) -> Result<(), String> {
    let (key, raw) =
        item.split_once('=').ok_or_else(|| "expected KEY=VALUE, e.g. gel.stiffness=500".to_string())?;
    let key = key.trim();
    let raw = raw.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(format!("`{key}` is not a dotted key such as run.duration"));
    }
    let value = parse_value(raw);
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().expect("split yields at least one part");
    let mut node = table;
    for part in parts {
        let entry = node.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{part}` is a value, not a table, so `{key}` cannot be set"))?;
    }
    node.insert(last.to_string(), value);
    Ok(())
}

fn parse_value(raw: &str) -> toml::Value {
    let probe = format!("v = {raw}");
    match toml::from_str::<toml::Table>(&probe) {
        Ok(mut t) => t.remove("v").expect("the probe has key v"),
        Err(_) => toml::Value::String(raw.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_nested_values_with_their_toml_types() {
        let mut t: toml::Table = toml::from_str("[gel]\nstiffness = 2000.0\n").unwrap();
        apply_override(&mut t, "gel.stiffness=500").unwrap();
        apply_override(&mut t, "run.stop_when=coalesced").unwrap();
        apply_override(&mut t, "output.frames = true").unwrap();
        assert_eq!(t["gel"]["stiffness"].as_integer(), Some(500));
        assert_eq!(t["run"]["stop_when"].as_str(), Some("coalesced"));
        assert_eq!(t["output"]["frames"].as_bool(), Some(true));
        assert!(apply_override(&mut t, "gel.stiffness").is_err());
        assert!(apply_override(&mut t, "gel..x=1").is_err());
        assert!(apply_override(&mut t, "gel.stiffness.x=1").is_err());
    }
}
