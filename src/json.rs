//! JSON helpers shared by the library's config front ends: the deep merge of overrides into a
//! default (a scene's overrides, a short-form training config's `ppo`).

use serde_json::Value;

/// Recursively merges `over` into `base`: objects merge key by key, anything else replaces. An
/// object with a single key that is not the base's single key names another variant of a tagged
/// choice (`driver: {"gait": ...}` over `{"policy": ...}`, a flow): it replaces the base too.
pub fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Object(b), Value::Object(o))
            if !(b.len() == 1 && o.len() == 1 && b.keys().next() != o.keys().next()) =>
        {
            for (k, v) in o {
                merge(b.entry(k).or_insert(Value::Null), v);
            }
        }
        (b, o) => *b = o,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn merged(mut base: Value, over: Value) -> Value {
        merge(&mut base, over);
        base
    }

    #[test]
    fn objects_merge_key_by_key_and_the_rest_replaces() {
        let base = json!({"dt": 0.2, "ppo": {"seed": 1, "hidden": [64, 64]}, "name": "a"});
        let over = json!({"ppo": {"hidden": [4]}, "name": null, "extra": 3});
        assert_eq!(
            merged(base, over),
            json!({"dt": 0.2, "ppo": {"seed": 1, "hidden": [4]}, "name": null, "extra": 3})
        );
        // arrays and scalars replace whole, also by an object or an object by them
        assert_eq!(merged(json!([1, 2, 3]), json!([9])), json!([9]));
        assert_eq!(merged(json!(1), json!({"a": 1})), json!({"a": 1}));
        assert_eq!(merged(json!({"a": 1}), json!("idle")), json!("idle"));
        assert_eq!(merged(json!({"a": 1}), json!({})), json!({"a": 1}));
    }

    #[test]
    fn another_variant_of_a_tagged_choice_replaces_the_base() {
        // {"gait": ...} over {"policy": ...}: another variant, not a merge of the two
        assert_eq!(
            merged(json!({"policy": "p"}), json!({"gait": "sine"})),
            json!({"gait": "sine"})
        );
        // the same variant merges into it
        assert_eq!(
            merged(
                json!({"cellular": {"uv": 0.01, "cell": 1.0}}),
                json!({"cellular": {"uv": 0.03}})
            ),
            json!({"cellular": {"uv": 0.03, "cell": 1.0}})
        );
        // a single key over a base of several keys is an ordinary field
        assert_eq!(
            merged(json!({"a": 1, "b": 2}), json!({"c": 3})),
            json!({"a": 1, "b": 2, "c": 3})
        );
    }
}
