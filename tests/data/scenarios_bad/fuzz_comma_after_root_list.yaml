# expect: 2 - after a closed [ ] or { } list
[[]],
