path: ../data
names: [person, car]
