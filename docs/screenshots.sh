#!/usr/bin/env bash
# The theme screenshots in docs/ (theme-dark.html, theme-light.html,
# theme-mono.html): the console at 120x40 in tmux on the default mission,
# captured with its colours (`tmux capture-pane -e`) and made HTML by
# ansi2html (.ci/requirements.txt). Usage, from the repository:
#   bash docs/screenshots.sh [path/to/wxplan] [path/to/ansi2html]
set -euo pipefail
bin=${1:-target/release/wxplan}
a2h=${2:-ansi2html}
for theme in dark light mono; do
  s="wxplan-shot-$theme-$$"
  tmux new-session -d -s "$s" -x 120 -y 40 \
    "env LANG=C.UTF-8 LC_ALL= TERM=tmux-256color $bin tui --theme $theme --seed 1 missions/kmg-dlc.toml"
  # The run at the cap of the screenshot: let it plan, open the inspector,
  # move the cursor onto the map.
  sleep 6
  tmux send-keys -t "$s" i j j Right Right
  sleep 1
  # The page in the terminal colours each table is made for (ui::palette:
  # dark's light grey on black, light's and mono's black on white), where
  # ansi2html would put its own grey.
  light=()
  text='#E5E5E5' paper='#000000'
  if [ "$theme" != dark ]; then light=(--light-background) text='#000000' paper='#FFFFFF'; fi
  tmux capture-pane -t "$s" -e -p \
    | "$a2h" "${light[@]}" --scheme xterm --title "wxplan --theme $theme, 120x40" \
    | sed -e "s/^\.body_foreground { color: #[0-9A-Fa-f]*; }/.body_foreground { color: $text; }/" \
      -e "s/^\.body_background { background-color: #[0-9A-Fa-f]*; }/.body_background { background-color: $paper; }/" \
      -e "s/^\.inv_foreground { color: #[0-9A-Fa-f]*; }/.inv_foreground { color: $paper; }/" \
      -e "s/^\.inv_background { background-color: #[0-9A-Fa-f]*; }/.inv_background { background-color: $text; }/" \
    > "docs/theme-$theme.html"
  tmux kill-session -t "$s"
done
