#!/usr/bin/env bash
# Writes the man page hormodular(1) from the program's own --help texts, so it never drifts.
# usage: make-manpage.sh HORMODULAR_BINARY VERSION OUTPUT
set -euo pipefail
binary=$1 version=$2 output=$3
escape() { sed -e 's/\\/\\e/g' -e 's/^\./\\\&./' -e "s/^'/\\\\\&'/"; }
subcommands=$("$binary" --help | awk '/^Subcommands:/ {on = 1; next} on && NF {print $1}')
{
  echo ".TH HORMODULAR 1 \"\" \"hormodular $version\" \"User Commands\""
  echo ".SH NAME"
  echo "hormodular \\- evolve, discover and drive gaits of modular robots"
  echo ".SH SYNOPSIS"
  echo ".B hormodular"
  echo "\\fISUBCOMMAND\\fR [\\fIOPTIONS\\fR]"
  echo ".SH DESCRIPTION"
  echo ".nf"
  "$binary" --help | sed "s#$binary#hormodular#" | escape
  echo ".fi"
  echo ".SH SUBCOMMANDS"
  for s in $subcommands; do
    echo ".SS $s"
    echo ".nf"
    "$binary" "$s" --help | sed "s#$binary#hormodular#" | escape
    echo ".fi"
  done
  echo ".SH FILES"
  echo "Robots, gait tables and hardware data are installed in \\fIshare/hormodular\\fR beside \\fIbin\\fR."
} > "$output.tmp"
mv "$output.tmp" "$output"
