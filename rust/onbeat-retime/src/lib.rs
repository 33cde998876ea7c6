//! Re-timing a motion through matched feature points and beats: monotone time maps and warp resampling.
