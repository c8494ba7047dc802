//! Renderings of the scenario schema ([`mm_sim::registry::Registry::scenario_schema`]) that
//! the repository commits: the block-kind tables of `docs/scenarios.md` and the keyword
//! overloads of the Python classes of `mm.blocks` (`crates/mm-py/python/mm/blocks.py`). One command writes
//! them all, `cargo run -p mm-cli --example regenerate`; a test fails when a committed
//! rendering is stale, so a new kind's docs are its doc comments and nothing else.

use serde_json::Value;

/// The first line of a generated table in a Markdown file; `{key}` is the family's table.
pub fn begin_marker(key: &str) -> String {
    format!("<!-- kinds of [{key}]: generated from the schema by `cargo run -p mm-cli --example regenerate` -->")
}

/// The line after a generated table.
pub const END_MARKER: &str = "<!-- end of generated kinds -->";

fn one_line(text: &str) -> String {
    text.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace('|', "\\|")
}

/// The kind's description without the `Keys of `kind = "…"`: ` lead of the config docs.
fn kind_description(text: &str) -> String {
    let t = one_line(text);
    match t.strip_prefix("Keys of `kind = \"") {
        Some(rest) => match rest.split_once("\"`: ") {
            Some((_, d)) => upper_first(d),
            None => t,
        },
        None => t,
    }
}

fn upper_first(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// One kind of a family in the schema: its name, its schema object (`then` branch) and
/// its keys, required ones first (in the type's order), then the optional ones by name.
struct KindDoc<'a> {
    kind: &'a str,
    schema: &'a Value,
    keys: Vec<(&'a str, &'a Value, bool)>,
}

/// The kinds of the family `key` in `schema`, in registration order.
fn kind_docs<'a>(schema: &'a Value, key: &str) -> Result<Vec<KindDoc<'a>>, String> {
    let branches = schema["$defs"][key]["allOf"]
        .as_array()
        .ok_or_else(|| format!("the schema has no block family `{key}`"))?;
    branches
        .iter()
        .map(|b| {
            let then = &b["then"];
            let kind = then["properties"]["kind"]["const"]
                .as_str()
                .ok_or_else(|| format!("{key}: a kind without a `kind` constant"))?;
            let required: Vec<&str> = then["required"]
                .as_array()
                .map(|r| r.iter().filter_map(Value::as_str).collect())
                .unwrap_or_default();
            let mut keys: Vec<(&str, &Value, bool)> = then["properties"]
                .as_object()
                .map(|p| {
                    p.iter()
                        .filter(|(k, _)| *k != "kind")
                        .map(|(k, v)| (k.as_str(), v, required.contains(&k.as_str())))
                        .collect()
                })
                .unwrap_or_default();
            keys.sort_by_key(|(n, _, _)| {
                (
                    required.iter().position(|r| r == n).unwrap_or(usize::MAX),
                    n.to_string(),
                )
            });
            Ok(KindDoc {
                kind,
                schema: then,
                keys,
            })
        })
        .collect()
}

/// The Markdown table of the kinds of the family `key` (`"controller.force_law"`) in
/// `schema`; `default_kind` is marked "(default)".
///
/// # Errors
/// A message if the schema has no such family or a kind has no schema object.
pub fn kinds_table(
    schema: &Value,
    key: &str,
    default_kind: Option<&str>,
) -> Result<String, String> {
    let mut out = String::from("| `kind` | keys | meaning |\n|---|---|---|\n");
    for k in kind_docs(schema, key)? {
        let keys: Vec<String> = k
            .keys
            .iter()
            .map(|(n, p, required)| {
                let d = p["description"].as_str().map(one_line).unwrap_or_default();
                let req = if *required { " (required)" } else { "" };
                format!("`{n}`{req}: {d}")
            })
            .collect();
        let mark = if Some(k.kind) == default_kind {
            " (default)"
        } else {
            ""
        };
        out.push_str(&format!(
            "| `\"{}\"`{mark} | {} | {} |\n",
            k.kind,
            keys.join("<br>"),
            k.schema["description"]
                .as_str()
                .map(kind_description)
                .unwrap_or_default()
        ));
    }
    Ok(out)
}

/// `doc` with every generated table (between [`begin_marker`] and [`END_MARKER`]) replaced
/// by the table of its family in `schema`; `defaults` gives each family's default kind.
///
/// # Errors
/// A message for an unterminated table or a family the schema lacks.
pub fn with_tables(
    doc: &str,
    schema: &Value,
    defaults: &dyn Fn(&str) -> Option<&'static str>,
) -> Result<String, String> {
    let mut out = String::with_capacity(doc.len());
    let mut rest = doc;
    let lead = "<!-- kinds of [";
    while let Some(i) = rest.find(lead) {
        let after = &rest[i + lead.len()..];
        let key = after
            .split_once(']')
            .map(|(k, _)| k)
            .ok_or("a generated-table marker without `]`")?;
        let line_end = rest[i..].find('\n').map_or(rest.len(), |e| i + e + 1);
        let end = rest[line_end..]
            .find(END_MARKER)
            .ok_or_else(|| format!("the table of [{key}] has no `{END_MARKER}`"))?;
        out.push_str(&rest[..i]);
        out.push_str(&begin_marker(key));
        out.push('\n');
        out.push_str(&kinds_table(schema, key, defaults(key))?);
        out.push_str(END_MARKER);
        rest = &rest[line_end + end + END_MARKER.len()..];
    }
    out.push_str(rest);
    Ok(out)
}

/// The default kind of each shipped family (the kind a scenario gets without the table).
pub fn shipped_default(key: &str) -> Option<&'static str> {
    use mm_sim::scenario::{ComposerConfig, ForceLawConfig, ObserverConfig, PlantConfig};
    match key {
        "controller.observer" => Some(ObserverConfig::default().kind()),
        "controller.force_law" => Some(ForceLawConfig::default().kind()),
        "controller.composer" => Some(ComposerConfig::default().kind()),
        "plant" => Some(PlantConfig::default().kind()),
        _ => None,
    }
}

/// The first line of generated overloads in a Python class body.
pub fn python_begin_marker(key: &str) -> String {
    format!("    # kinds of [{key}]: generated from the schema by `cargo run -p mm-cli --example regenerate`")
}

/// The line after generated overloads.
pub const PYTHON_END_MARKER: &str = "    # end of generated kinds";

/// The Python type of a property schema (`Axes`, `float`, `Sequence[float]`, …), as the
/// keyword arguments of `mm.blocks` take it.
fn python_type(schema: &Value, p: &Value) -> String {
    if let Some(r) = p["$ref"].as_str() {
        let name = r.rsplit('/').next().unwrap_or("");
        return match name {
            "Axes" => "Axes".into(),
            "PerCoordinate" => "PerCoordinate".into(),
            "HeadingConfig" => "Heading".into(),
            "controller.force_law" => "ForceLaw | dict[str, Any]".into(),
            "controller.resolver" => "Resolver | dict[str, Any]".into(),
            "controller.observer" => "Observer | dict[str, Any]".into(),
            _ => {
                let def = &schema["$defs"][name];
                let consts: Option<Vec<Value>> = def["oneOf"]
                    .as_array()
                    .and_then(|o| o.iter().map(|v| v.get("const").cloned()).collect());
                match def["enum"].as_array().cloned().or(consts) {
                    Some(values) if values.iter().all(Value::is_string) => literal(&values),
                    _ if def["oneOf"].is_array() || def["type"] == "object" => {
                        "dict[str, Any]".into()
                    }
                    _ => "Any".into(),
                }
            }
        };
    }
    if let Some(any) = p["anyOf"].as_array() {
        let kinds: Vec<String> = any
            .iter()
            .filter(|a| a["type"] != "null")
            .map(|a| python_type(schema, a))
            .collect();
        return kinds.join(" | ");
    }
    if let Some(values) = p["enum"].as_array() {
        return literal(values);
    }
    let ty = match &p["type"] {
        Value::String(t) => t.as_str(),
        Value::Array(ts) => ts
            .iter()
            .filter_map(Value::as_str)
            .find(|t| *t != "null")
            .unwrap_or(""),
        _ => "",
    };
    match ty {
        "number" => "float".into(),
        "integer" => "int".into(),
        "boolean" => "bool".into(),
        "string" => "str".into(),
        "object" => "dict[str, Any]".into(),
        "array" => format!("Sequence[{}]", python_type(schema, &p["items"])),
        _ => "Any".into(),
    }
}

fn literal(values: &[Value]) -> String {
    let v: Vec<String> = values.iter().map(|v| v.to_string()).collect();
    format!("Literal[{}]", v.join(", "))
}

/// `text` wrapped at `width` columns, each line prefixed by `indent`.
fn wrap(text: &str, indent: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty()
            && indent.len() + line.chars().count() + 1 + word.chars().count() > width
        {
            out.push_str(indent);
            out.push_str(&line);
            out.push('\n');
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push_str(indent);
        out.push_str(&line);
        out.push('\n');
    }
    out
}

/// The `@overload`s of `__init__` of the `mm.blocks` class of family `key`: one per kind, its
/// keys as keyword arguments (required ones without a default), its docs as the docstring.
///
/// # Errors
/// A message if the schema has no such family.
pub fn python_overloads(schema: &Value, key: &str) -> Result<String, String> {
    let mut out = String::new();
    for k in kind_docs(schema, key)? {
        out.push_str("    @overload\n");
        out.push_str("    def __init__(\n        self,\n");
        out.push_str(&format!("        kind: Literal[\"{}\"],\n", k.kind));
        if !k.keys.is_empty() {
            out.push_str("        *,\n");
        }
        let mut doc = k.schema["description"]
            .as_str()
            .map(kind_description)
            .unwrap_or_default()
            .replace("\\|", "|");
        for (n, p, required) in &k.keys {
            let ty = python_type(schema, p);
            if *required {
                out.push_str(&format!("        {n}: {ty},\n"));
            } else {
                out.push_str(&format!("        {n}: {ty} | None = None,\n"));
            }
            if let Some(d) = p["description"].as_str() {
                doc.push_str(&format!(" {n}: {}", one_line(d).replace("\\|", "|")));
            }
        }
        out.push_str("    ) -> None:\n");
        let doc = doc.replace('\\', "\\\\").replace("\"\"\"", "\\\"\"\"");
        let body = wrap(&doc, "        ", 96);
        out.push_str(&format!("        \"\"\"{}\"\"\"\n\n", body.trim()));
    }
    Ok(out)
}

/// `text` (Python source) with the generated overloads of every family (between
/// [`python_begin_marker`] and [`PYTHON_END_MARKER`]) rendered from `schema`.
///
/// # Errors
/// A message for an unterminated block or a family the schema lacks.
pub fn with_python_overloads(text: &str, schema: &Value) -> Result<String, String> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    let lead = "    # kinds of [";
    while let Some(i) = rest.find(lead) {
        let after = &rest[i + lead.len()..];
        let key = after
            .split_once(']')
            .map(|(k, _)| k)
            .ok_or("a generated-overloads marker without `]`")?;
        let line_end = rest[i..].find('\n').map_or(rest.len(), |e| i + e + 1);
        let end = rest[line_end..]
            .find(PYTHON_END_MARKER)
            .ok_or_else(|| format!("the overloads of [{key}] have no end marker"))?;
        out.push_str(&rest[..i]);
        out.push_str(&python_begin_marker(key));
        out.push('\n');
        out.push_str(&python_overloads(schema, key)?);
        out.push_str(PYTHON_END_MARKER);
        rest = &rest[line_end + end + PYTHON_END_MARKER.len()..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kinds_table_lists_every_kind_with_its_keys_and_description() {
        let schema = mm_sim::registry::Registry::builtin().scenario_schema();
        let t = kinds_table(&schema, "controller.force_law", Some("none")).unwrap();
        assert!(
            t.contains("| `\"none\"` (default) |  | No force law: p_f = 0. |"),
            "{t}"
        );
        assert!(t.contains("`k_p` (required): K_P, m/N."), "{t}");
        assert!(t.contains("| `\"hybrid\"` |"), "{t}");
        assert!(t.contains("\\|p_f\\| limit per axis"), "pipes escaped: {t}");
        let kinds = mm_sim::registry::Registry::builtin()
            .kinds_of("controller.force_law")
            .unwrap();
        assert_eq!(t.lines().count(), 2 + kinds.len());
    }

    #[test]
    fn tables_between_markers_are_replaced_and_the_rest_kept() {
        let schema = mm_sim::registry::Registry::builtin().scenario_schema();
        let doc = format!(
            "intro\n{}\nstale\n{END_MARKER}\noutro\n",
            begin_marker("controller.composer")
        );
        let new = with_tables(&doc, &schema, &shipped_default).unwrap();
        assert!(
            new.starts_with("intro\n<!-- kinds of [controller.composer]"),
            "{new}"
        );
        assert!(!new.contains("stale"));
        assert!(new.contains("| `\"parallel\"` (default) |"), "{new}");
        assert!(new.ends_with(&format!("{END_MARKER}\noutro\n")), "{new}");
        assert!(with_tables("x <!-- kinds of [plant]: y\n", &schema, &shipped_default).is_err());
        assert!(with_tables(
            &doc.replace("composer", "nothing"),
            &schema,
            &shipped_default
        )
        .is_err());
    }
}
