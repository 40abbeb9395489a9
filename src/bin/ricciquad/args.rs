//! A small command-line parser: positional arguments and `--flag value` options.

use ricciquad::Error;
use std::collections::BTreeMap;
use std::str::FromStr;

/// Parsed arguments of one subcommand.
pub struct Args {
    positional: Vec<String>,
    options: BTreeMap<String, Option<String>>,
}

impl Args {
    /// Splits `raw` into positionals and options. `switches` are the options
    /// that take no value; every other `--name` takes the next argument.
    pub fn parse(raw: &[String], switches: &[&str]) -> Result<Args, Error> {
        let mut positional = Vec::new();
        let mut options = BTreeMap::new();
        let mut iter = raw.iter();
        while let Some(arg) = iter.next() {
            if let Some(name) = arg.strip_prefix("--") {
                let (name, inline) = match name.split_once('=') {
                    Some((n, v)) => (n, Some(v.to_string())),
                    None => (name, None),
                };
                let value = if switches.contains(&name) {
                    None
                } else {
                    Some(match inline {
                        Some(v) => v,
                        None => iter.next().cloned().ok_or_else(|| Error::invalid_option(name, "expects a value"))?,
                    })
                };
                options.insert(name.to_string(), value);
            } else if arg == "-o" {
                let value = iter.next().cloned().ok_or_else(|| Error::invalid_option("-o", "expects a file name"))?;
                options.insert("output".to_string(), Some(value));
            } else {
                positional.push(arg.clone());
            }
        }
        Ok(Args { positional, options })
    }

    /// The `i`-th positional argument, or an error naming it.
    pub fn positional(&self, i: usize, what: &str) -> Result<&str, Error> {
        self.positional.get(i).map(String::as_str).ok_or_else(|| Error::invalid_option(what, "missing"))
    }

    /// Fails on any option not in `known` and on a second positional
    /// argument (every subcommand reads one MESH): typos and a value given
    /// to a switch must not be silently ignored.
    pub fn reject_unknown(&self, known: &[&str]) -> Result<(), Error> {
        if let Some(k) = self.options.keys().find(|k| !known.contains(&k.as_str())) {
            return Err(Error::invalid_option(format!("--{k}"), "unknown option"));
        }
        match self.positional.get(1) {
            Some(extra) => Err(Error::invalid_option("MESH", format!("unexpected second argument {extra:?}: one mesh is read"))),
            None => Ok(()),
        }
    }

    /// True when switch `name` was given.
    pub fn flag(&self, name: &str) -> bool {
        self.options.contains_key(name)
    }

    /// The raw text of option `name`.
    pub fn text(&self, name: &str) -> Option<&str> {
        self.options.get(name).and_then(|v| v.as_deref())
    }

    /// Option `name` parsed as `T`, if given.
    pub fn value<T: FromStr>(&self, name: &str) -> Result<Option<T>, Error> {
        self.text(name)
            .map(|t| t.parse::<T>().map_err(|_| Error::invalid_option(format!("--{name}"), format!("cannot parse {t:?}"))))
            .transpose()
    }
}
