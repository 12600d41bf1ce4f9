# expect: 3 - starts with ','
- e[
,
