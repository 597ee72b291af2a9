#!/usr/bin/env bash
# bad_inputs_test.sh: runs every file of tests/data/bad_inputs/expected.tsv through a real app.
# Each run must exit with the listed status (a signal or crash fails), print nothing on stdout
# and one line on stderr that starts with the app and the named file and holds the expected
# text, and write nothing: a fresh --out folder is never made, and an existing run folder
# given with --overwrite keeps its file.  Usage: bad_inputs_test.sh APP CORPUS_DIR
set -u
app=$1
corpus=$(cd "$2" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count=0 failures=0

while IFS=$'\t' read -r file kind status named expect; do
    [[ -z $file || $file == \#* ]] && continue
    count=$((count + 1))
    path=$corpus/$file
    [[ $named == - ]] && named=$file
    case $kind in
        scene) args=("$path") ;;
        config) args=(--config "$path") ;;
        *) echo "FAIL $file: unknown kind '$kind'"; failures=$((failures + 1)); continue ;;
    esac
    for mode in fresh kept; do
        if [[ $mode == fresh ]]; then
            out=$tmp/fresh$count extra=()
        else
            out=$tmp/kept extra=(--overwrite)
            rm -rf "$out" && mkdir "$out" && echo "an earlier run" >"$out/timeseries.tsv"
        fi
        "$app" "${args[@]}" --out "$out" "${extra[@]}" >"$tmp/stdout" 2>"$tmp/stderr"
        rc=$?
        problems=()
        ((rc > 128)) && problems+=("killed by signal $((rc - 128))")
        [[ $rc == "$status" ]] || problems+=("exit status $rc, expected $status")
        [[ -s $tmp/stdout ]] && problems+=("wrote to stdout")
        [[ $(wc -l <"$tmp/stderr") == 1 ]] || problems+=("stderr is not one line")
        message=$(head -n 1 "$tmp/stderr")
        [[ $message == "$(basename "$app"): $corpus/$named"* ]] || problems+=("does not name $named first")
        [[ $message == *"$expect"* ]] || problems+=("lacks '$expect'")
        if [[ $mode == fresh ]]; then
            [[ -e $out ]] && problems+=("created the run folder")
        else
            [[ $(ls -A "$out") == timeseries.tsv && $(cat "$out/timeseries.tsv") == "an earlier run" ]] ||
                problems+=("changed the existing run folder: $(ls -A "$out" | tr '\n' ' ')")
        fi
        if ((${#problems[@]})); then
            failures=$((failures + 1))
            printf 'FAIL %s (%s): %s\n  stderr: %s\n' "$file" "$mode" "$(IFS=';'; echo "${problems[*]}")" "$message"
        fi
    done
done <"$corpus/expected.tsv"

echo "bad inputs: $count files, 2 runs each, $failures failing runs"
((count >= 20 && failures == 0))
