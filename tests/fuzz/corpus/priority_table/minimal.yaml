target: dog
