//! Order-preserving assignment of a target's feature points to a source's beats
//! (ALGORITHM.md section 3).
//!
//! Every feature point `v_j` gets its own beat `u_{k(j)}`, with `k` strictly increasing,
//! so that the re-timed target keeps its key moments in their original order; among all
//! such assignments the one with the least total squared distance `(u - v)^2` is chosen
//! by dynamic programming over the `M x N` table
//! `D[i][j] = min(D[i-1][j], D[i-1][j-1] + d(u_i, v_j))`.
//!
//! [`match_points_paced`] chooses among the beats by the playback speed each choice
//! implies instead (a natural pace, bounded speeds, trailing points past the output's end
//! left unmatched, and on request leading ones shown in an intro before the first beat);
//! the paper's cost stays in [`match_points`].
//!
//! When there are fewer beats than feature points no such assignment exists:
//! [`match_points`] says so with [`MatchError::TooFewBeats`], and [`extend_beats`] offers the
//! usual remedy (continue the source's beats at its period).

mod dp;
mod error;
mod extend;
mod pace;

pub use dp::{match_cost, match_points};
pub use error::{MatchError, Sequence};
pub use extend::extend_beats;
pub use pace::{match_points_paced, paced_cost, PaceParams, Paced, ValidPaceParams};
