//! Numbers as people say them: "650", "six hundred and fifty", "six fifty",
//! "about six hundred fifty"; "4.2" as "four point two". A catalog value
//! keeps its digits in the text the learner sees only some of the time.

use rand::Rng;

const ONES: &[&str] = &[
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
];
const TENS: &[&str] = &[
    "", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety",
];

fn below_hundred(n: u64) -> String {
    if n < 20 {
        ONES[n as usize].to_owned()
    } else if n.is_multiple_of(10) {
        TENS[(n / 10) as usize].to_owned()
    } else {
        format!("{} {}", TENS[(n / 10) as usize], ONES[(n % 10) as usize])
    }
}

/// `n` in words ("one thousand four hundred and fifteen"); `and` joins
/// hundreds and the rest, as British and many American speakers say it.
pub fn in_words(n: u64, and: bool) -> String {
    if n >= 1_000_000 {
        return n.to_string();
    }
    let mut parts = Vec::new();
    let (th, rest) = (n / 1000, n % 1000);
    if th > 0 {
        parts.push(format!("{} thousand", in_words(th, and)));
    }
    let (h, r) = (rest / 100, rest % 100);
    if h > 0 {
        parts.push(format!("{} hundred", ONES[h as usize]));
    }
    if r > 0 || parts.is_empty() {
        if !parts.is_empty() && and {
            parts.push("and".to_owned());
        }
        parts.push(below_hundred(r));
    }
    parts.join(" ")
}

/// One way of saying the number written `digits` ("650", "4.2", "12800").
pub fn say<R: Rng + ?Sized>(digits: &str, rng: &mut R) -> String {
    if let Some((a, b)) = digits.split_once('.') {
        let (Ok(a), true) = (a.parse::<u64>(), b.chars().all(|c| c.is_ascii_digit())) else {
            return digits.to_owned();
        };
        if rng.random_bool(0.5) {
            return digits.to_owned();
        }
        let frac: Vec<&str> = b
            .chars()
            .filter_map(|c| c.to_digit(10).map(|d| ONES[d as usize]))
            .collect();
        return format!("{} point {}", in_words(a, false), frac.join(" "));
    }
    let Ok(n) = digits.parse::<u64>() else {
        return digits.to_owned();
    };
    match rng.random_range(0..10) {
        0..=3 => digits.to_owned(),
        4..=5 => in_words(n, true),
        6 => in_words(n, false),
        // "six fifty", "twelve hundred", "fourteen fifteen": pairs of digits.
        7 if (100..10_000).contains(&n) && n % 100 != 0 && n / 100 < 100 => {
            format!("{} {}", below_hundred(n / 100), pair(n % 100))
        }
        8 if (1100..10_000).contains(&n) && n % 100 == 0 => {
            format!("{} hundred", below_hundred(n / 100))
        }
        _ => in_words(n, rng.random_bool(0.5)),
    }
}

fn pair(n: u64) -> String {
    if n < 10 {
        format!("oh {}", ONES[n as usize])
    } else {
        below_hundred(n)
    }
}

/// `text` with each number in it said one way or another.
pub fn say_numbers<R: Rng + ?Sized>(text: &str, rng: &mut R) -> String {
    text.split_whitespace()
        .map(|w| {
            if w.chars().next().is_some_and(|c| c.is_ascii_digit())
                && w.chars().all(|c| c.is_ascii_digit() || c == '.')
            {
                say(w, rng)
            } else {
                w.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_words() {
        assert_eq!(in_words(650, true), "six hundred and fifty");
        assert_eq!(in_words(1415, false), "one thousand four hundred fifteen");
        assert_eq!(in_words(12800, false), "twelve thousand eight hundred");
        assert_eq!(in_words(20, true), "twenty");
    }
}
