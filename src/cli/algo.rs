//! The algorithms as command-line values (`--algo`, `--algos`): the core's
//! [`Algorithm`] knows nothing of clap (it lives in `wxplan-core`, which has
//! no clap, so clap's `ValueEnum` cannot be implemented for it here); this
//! parser is where it learns its names and their help.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};

use crate::planner::Algorithm;

/// The name and the help `--help` shows for an algorithm.
fn possible_value(a: Algorithm) -> PossibleValue {
    let value = PossibleValue::new(a.name());
    match a {
        Algorithm::QlearnTime => value.help("Q-learning with minus the step's flight time as reward"),
        Algorithm::IiwdPaper => {
            value.help("IIWD as the paper prints it (the paper preset over the mission's [iiwd] numbers)")
        }
        _ => value,
    }
}

/// The value parser of `--algo` and `--algos`: one of [`Algorithm::ALL`] by
/// its name; clap refuses any other word and lists the names.
pub fn parser() -> impl TypedValueParser<Value = Algorithm> {
    PossibleValuesParser::new(Algorithm::ALL.map(possible_value)).map(|name| {
        // The possible values are exactly the algorithms' names.
        Algorithm::from_name(&name).unwrap_or(Algorithm::Iiwd)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(word: &str) -> Result<Algorithm, clap::Error> {
        let cmd = clap::Command::new("t").arg(clap::Arg::new("algo").long("algo").value_parser(parser()));
        let m = cmd.try_get_matches_from(["t", "--algo", word])?;
        Ok(*m.get_one::<Algorithm>("algo").expect("given"))
    }

    #[test]
    fn every_algorithm_parses_from_its_name_and_nothing_else_does() {
        for a in Algorithm::ALL {
            assert_eq!(parse(a.name()).ok(), Some(a));
            assert_eq!(Algorithm::from_name(a.name()), Some(a));
        }
        let e = parse("sa").expect_err("not an algorithm").to_string();
        assert!(e.contains("iiwd") && e.contains("qlearn-time"), "{e}");
    }
}
