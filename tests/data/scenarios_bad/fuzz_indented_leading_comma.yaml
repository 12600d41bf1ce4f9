# expect: 3 - starts with ','
 -
 ,
