# expect: a key in the model file contains a NUL character (\0) after 'cmfm_model'
# expect-line: 5
# expect-column: 1
# A NUL in a key: the message would be cut at it.
"cmfm_model\0": 1
parameters:
  L: 1.0
