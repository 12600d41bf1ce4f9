# expect: 1 - the file is empty
