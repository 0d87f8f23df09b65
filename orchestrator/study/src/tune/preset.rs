//! A preset as an SSP 1.0 parameter-value file (`.ssv`), the form the controller FMUs ship
//! theirs in (`resources/NAME.ssv`): what `orchestrator tune` writes its best parameters as.

use ssp_system::ParameterValue;

/// Escapes text for an XML attribute value or a comment.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The text of `value`: reals in their shortest round-trip form (`ryu`), so the preset reads
/// back to the same bits.
fn value_element(value: &ParameterValue) -> String {
    match value {
        ParameterValue::Real(v) => {
            let text = if v.is_finite() {
                let mut buffer = ryu::Buffer::new();
                let t = buffer.format_finite(*v).to_string();
                t.strip_suffix(".0").map_or(t.clone(), str::to_string)
            } else {
                format!("{v}")
            };
            format!("<ssv:Real value=\"{text}\"/>")
        }
        ParameterValue::Integer(v) => format!("<ssv:Integer value=\"{v}\"/>"),
        ParameterValue::Boolean(v) => format!("<ssv:Boolean value=\"{v}\"/>"),
        ParameterValue::String(v) => format!("<ssv:String value=\"{}\"/>", escape(v)),
        ParameterValue::Enumeration(v) => format!("<ssv:Enumeration value=\"{}\"/>", escape(v)),
    }
}

/// The `.ssv` text of preset `name` with `parameters` (FMU variable names, without the
/// component), a one-line `description` and a longer `comment` (each line a line of the XML
/// comment).
pub fn ssv_text(
    name: &str,
    description: &str,
    comment: &[String],
    parameters: &[(String, ParameterValue)],
) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    if !comment.is_empty() {
        // "--" may not appear inside an XML comment.
        let lines: Vec<String> = comment.iter().map(|l| l.replace("--", "- -")).collect();
        out.push_str(&format!("<!-- {} -->\n", lines.join("\n     ")));
    }
    out.push_str(&format!(
        "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         version=\"1.0\" name=\"{}\" description=\"{}\">\n  <ssv:Parameters>\n",
        escape(name),
        escape(description)
    ));
    for (parameter, value) in parameters {
        out.push_str(&format!(
            "    <ssv:Parameter name=\"{}\">{}</ssv:Parameter>\n",
            escape(parameter),
            value_element(value)
        ));
    }
    out.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    out
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn the_written_preset_reads_back_to_the_same_values() {
        let parameters = vec![
            ("W_h".to_string(), ParameterValue::Real(1.8373625362811)),
            ("W_v".to_string(), ParameterValue::Real(2.0)),
            ("u2_min".to_string(), ParameterValue::Real(-0.4455)),
            (
                "switching".to_string(),
                ParameterValue::Enumeration("sign".into()),
            ),
            ("adapt".to_string(), ParameterValue::Boolean(true)),
        ];
        let text = ssv_text(
            "tuned",
            "a \"tuned\" set <1>",
            &[
                "line one -- with dashes".to_string(),
                "line two".to_string(),
            ],
            &parameters,
        );
        let set = ssp_system::parse_ssv(&text, Path::new("tuned.ssv")).unwrap();
        assert_eq!(set.name, "tuned");
        let read: Vec<(String, ParameterValue)> = set
            .parameters
            .into_iter()
            .map(|p| (p.name, p.value))
            .collect();
        assert_eq!(read, parameters);
        assert!(text.contains("<ssv:Real value=\"2\"/>"), "{text}");
        assert!(!text.contains("-- with"), "{text}");
    }
}
