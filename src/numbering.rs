//! How people count straights and strokes: from 1, wherever a person reads or types a
//! number (the CLI's flags and text, the app, Rerun labels, file names). The data count from
//! 0 (array positions, the `index` fields of the JSON files, whose format documents say so).

/// The number a person reads for the item at `index`.
pub fn number(index: usize) -> usize {
    index + 1
}

/// The one message for a straight or stroke number (`what`, e.g. `straight`) that a
/// recording with `count` of them does not have, with the valid range.
pub fn out_of_range(what: &str, number: usize, count: usize) -> String {
    out_of_range_as(what, what, number, count)
}

/// [`out_of_range`] with the number named by `label` (a flag: `--against-straight`).
pub fn out_of_range_as(label: &str, what: &str, number: usize, count: usize) -> String {
    let range = match count {
        0 => format!("the recording has no {what}"),
        1 => format!("the recording has {what} 1 only"),
        n => format!("the recording has {what}s 1–{n}"),
    };
    let counted = if number == 0 {
        format!(" ({what}s are counted from 1)")
    } else {
        String::new()
    };
    format!("{label} {number}: {range}{counted}")
}

/// A number that names none of the `count` things (straights, strokes) a recording has.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", out_of_range_as(label, what, *number, *count))]
pub struct OutOfRange {
    /// What names the number (`--straight`, `straight`).
    pub label: String,
    /// What is numbered (`straight`).
    pub what: String,
    pub number: usize,
    pub count: usize,
}

/// The index of the `what` numbered `number` among `count`.
pub fn index_of(what: &str, number: usize, count: usize) -> Result<usize, OutOfRange> {
    index_as(what, what, number, count)
}

/// [`index_of`] with the number named by `label` in the message.
pub fn index_as(label: &str, what: &str, number: usize, count: usize) -> Result<usize, OutOfRange> {
    if (1..=count).contains(&number) {
        Ok(number - 1)
    } else {
        Err(OutOfRange {
            label: label.into(),
            what: what.into(),
            number,
            count,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_count_from_one_and_a_wrong_one_says_the_range() {
        assert_eq!(number(0), 1);
        assert_eq!(index_of("straight", 3, 3), Ok(2));
        assert_eq!(
            index_of("straight", 9, 3).unwrap_err().to_string(),
            "straight 9: the recording has straights 1–3"
        );
        assert_eq!(
            index_of("straight", 0, 3).unwrap_err().to_string(),
            "straight 0: the recording has straights 1–3 (straights are counted from 1)"
        );
        assert_eq!(
            index_of("stroke", 2, 1).unwrap_err().to_string(),
            "stroke 2: the recording has stroke 1 only"
        );
        assert_eq!(
            index_of("straight", 1, 0).unwrap_err().to_string(),
            "straight 1: the recording has no straight"
        );
    }
}
