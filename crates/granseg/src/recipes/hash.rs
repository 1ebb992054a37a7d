//! Stable identity of a run: canonical serialisation of its effective config and the
//! 64-bit FNV-1a hash of it.
//!
//! `std`'s `DefaultHasher` is not stable across Rust versions, so the run cache uses
//! FNV-1a (Fowler, Noll, Vo), written out here: offset basis `0xcbf29ce484222325`,
//! prime `0x100000001b3`, `h = (h xor byte) * prime` for every byte.
//!
//! The canonical form of a TOML value: tables with keys sorted (byte order) as
//! `{"k":v,...}`, arrays as `[v,...]`, strings JSON-quoted, integers in decimal, floats by
//! Rust's shortest round-trip formatting (`{:?}`, so `2.0` and `2` differ: a float key stays
//! a float), booleans `true`/`false`, datetimes by their TOML text.

/// FNV-1a 64-bit hash of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Canonical text of a TOML value (see the module doc).
pub fn canonical(v: &toml::Value) -> String {
    let mut s = String::new();
    write_canonical(v, &mut s);
    s
}

fn write_canonical(v: &toml::Value, out: &mut String) {
    match v {
        toml::Value::String(x) => {
            out.push_str(&serde_json::to_string(x).unwrap_or_default());
        }
        toml::Value::Integer(i) => out.push_str(&i.to_string()),
        toml::Value::Float(f) => out.push_str(&format!("{f:?}")),
        toml::Value::Boolean(b) => out.push_str(if *b { "true" } else { "false" }),
        toml::Value::Datetime(d) => out.push_str(&format!("\"{d}\"")),
        toml::Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_canonical(x, out);
            }
            out.push(']');
        }
        toml::Value::Table(t) => write_table(t, out),
    }
}

fn write_table(t: &toml::Table, out: &mut String) {
    let mut keys: Vec<&String> = t.keys().collect();
    keys.sort();
    out.push('{');
    for (i, k) in keys.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&serde_json::to_string(k).unwrap_or_default());
        out.push(':');
        write_canonical(&t[k.as_str()], out);
    }
    out.push('}');
}

/// Canonical text of a table.
pub fn canonical_table(t: &toml::Table) -> String {
    let mut s = String::new();
    write_table(t, &mut s);
    s
}

/// Identity of a run: 16 hex digits of FNV-1a over `"granseg-run-v1\n<engine>\n<canonical config>"`.
pub fn run_id(engine: &str, config: &toml::Table) -> String {
    let text = format!("granseg-run-v1\n{engine}\n{}", canonical_table(config));
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_reference_values() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn key_order_does_not_matter_but_values_do() {
        let a: toml::Table = toml::from_str("x = 1\ny = 2.0\n[t]\nb = 'q'\na = [1, 2]").unwrap();
        let b: toml::Table = toml::from_str("[t]\na = [1, 2]\nb = 'q'\n[other]").unwrap();
        let mut b = b;
        b.remove("other");
        b.insert("y".into(), toml::Value::Float(2.0));
        b.insert("x".into(), toml::Value::Integer(1));
        assert_eq!(run_id("dsmc", &a), run_id("dsmc", &b));
        assert_eq!(
            canonical_table(&a),
            r#"{"t":{"a":[1,2],"b":"q"},"x":1,"y":2.0}"#
        );
        b.insert("y".into(), toml::Value::Float(2.5));
        assert_ne!(run_id("dsmc", &a), run_id("dsmc", &b));
        assert_ne!(run_id("dsmc", &a), run_id("md", &a));
    }
}
