# expect: the file is empty
# expect-line: 1
# expect-column: 1
# Comments only: an empty file is reported at 1:1, not 0:0.
