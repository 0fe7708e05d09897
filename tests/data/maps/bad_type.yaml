size: [10, ten, 5]
boxes: []
