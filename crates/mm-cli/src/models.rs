//! `mm-sim models`: the built-in models, one line each (`NAME  description`).

use super::CliError;
use mm_sim::models::BUILT_IN_MODELS as BUILT_INS;

/// The lines `mm-sim models` prints.
pub fn lines() -> Vec<String> {
    let width = BUILT_INS.iter().map(|b| b.name.len()).max().unwrap_or(0);
    BUILT_INS
        .iter()
        .map(|b| {
            let summary = b.summary.split_whitespace().collect::<Vec<_>>().join(" ");
            format!("{:width$}  {summary}", b.name)
        })
        .collect()
}

/// Runs `mm-sim models`.
///
/// # Errors
/// None today (the signature is that of every subcommand).
pub fn run() -> Result<(), CliError> {
    for l in lines() {
        println!("{l}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_built_in_has_one_line_starting_with_its_name() {
        let lines = super::lines();
        assert_eq!(lines.len(), super::BUILT_INS.len());
        for (l, b) in lines.iter().zip(super::BUILT_INS.iter()) {
            assert!(l.starts_with(b.name) && !l.contains('\n'));
        }
    }
}
