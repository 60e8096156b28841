// Pixel layout of the images tools/video draws: video frames, contact sheets and streaks
// (docs/videos.md, "Layout"). Every size and offset follows from these constants and the
// image sizes (W x H pixels, T time bins, P panels, scale s); tests compute what they expect
// from them. Text never overwrites a panel or a plot area: it is clipped to its own bar.
#pragma once

namespace tof::video::layout {

inline constexpr int kFontSize = 13;   // DejaVu Sans, nominal height in pixels
inline constexpr int kMinWidth = 360;  // frames, sheets and streaks are at least this wide: their text lines

// Video frame: panel p (W s x H s) at (p (W s + kGap), kLabelBar); then the time line, then the
// colour bar block. Width max(P W s + (P - 1) kGap, kMinWidth), height kLabelBar + H s +
// kTimeBar + kBarBlock, each rounded up to even (H.264 in yuv420p).
inline constexpr int kLabelBar = 18;  // above the panels: each panel's channel name
inline constexpr int kGap = 4;        // between the panels of one frame (black)
inline constexpr int kTimeBar = 20;   // below the panels: "t = ... ns   L = ... m"

// Colour bar block, the last kBarBlock rows of every image, as wide as the image: the bar
// (rows [kBarTop, kBarTop + kBarThickness) of the block, columns [kBarInset, width - kBarInset),
// value rising to the right), tick marks below it, tick labels, the unit line and a note line
// (tone map, and "per-frame normalised" when it applies).
inline constexpr int kBarBlock = 68;
inline constexpr int kBarTop = 4;
inline constexpr int kBarThickness = 10;
inline constexpr int kBarInset = 12;
inline constexpr int kTickLength = 3;
inline constexpr int kTickLabelTop = 18;
inline constexpr int kUnitTop = 34;
inline constexpr int kNoteTop = 50;

// Contact sheet of N tiles in C columns and R = ceil(N / C) rows. A tile is a frame's panel
// strip (P W s + (P - 1) kGap wide, H s high); its cell is max(strip width, kMinCellWidth)
// wide. Tile k (column k mod C, row k / C) sits at (col (cell + kSheetGap), kLabelBar +
// row (H s + kTimeBar)), its caption in the kTimeBar rows below it. Width max(C cell +
// (C - 1) kSheetGap, kMinWidth), height kLabelBar + R (H s + kTimeBar) + kBarBlock.
inline constexpr int kSheetGap = 16;
inline constexpr int kMinCellWidth = 200;

// Streak: the plot area (W s x T' s, T' the streak's time rows) at (kStreakLeft,
// kStreakHeader); the header holds the title line and the axis names; time ticks (ns) on the
// left margin, path-length ticks (m) on the right, column ticks and "pixel column" below.
// Width max(kStreakLeft + W s + kStreakRight, kMinWidth), height kStreakHeader + T' s +
// kStreakBottom + kBarBlock. A one-pixel gray frame surrounds the plot area (outside it).
inline constexpr int kStreakHeader = 38;
inline constexpr int kStreakLeft = 64;
inline constexpr int kStreakRight = 64;
inline constexpr int kStreakBottom = 36;
inline constexpr int kStreakTick = 5;  // tick mark length, outside the frame

}  // namespace tof::video::layout
