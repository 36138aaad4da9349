//! Steering requests: any words given to the parser `swarm control` and
//! the live view's `/control` share. Nothing may panic; a refusal names
//! what it refused; what is accepted reads back from its own words (the
//! summary records it so, and a replay parses it again).

use proptest::prelude::*;
use swarm_engine::steering::Request;

use crate::budget::cases;

/// Words that look like requests: the grammar's own, numbers and points
/// of every kind, and noise.
fn word() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "pause",
            "resume",
            "step",
            "stop",
            "rate",
            "kill",
            "cut-vertex",
            "random",
            "max-degree",
            "area",
            "robot",
            "random-robot",
            "jam",
            "unjam",
        ])
        .prop_map(str::to_string),
        any::<u32>().prop_map(|n| n.to_string()),
        any::<f64>().prop_map(|v| v.to_string()),
        (any::<f64>(), any::<f64>(), any::<f64>()).prop_map(|(x, y, z)| format!("{x},{y},{z}")),
        "[ -~]{0,12}",
    ]
}

proptest! {
    #![proptest_config(cases(2_000))]

    #[test]
    fn any_words_are_parsed_or_refused_by_name(words in prop::collection::vec(word(), 0..6)) {
        let text = words.join(" ");
        match Request::parse(&text) {
            Ok(request) => {
                let again = Request::parse(&request.to_string());
                prop_assert_eq!(again, Ok(request), "{}", text);
            }
            // It quotes the word it refused, or the whole request.
            Err(why) => {
                let named = text.split_whitespace().any(|w| why.contains(&format!("{w:?}")))
                    || why.contains(&format!("{:?}", text.trim()))
                    || (text.trim().is_empty() && why.contains("empty"));
                prop_assert!(named, "{}: {}", text, why);
            }
        }
    }
}
