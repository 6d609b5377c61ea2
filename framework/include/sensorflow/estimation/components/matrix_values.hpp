// Conversions between Eigen matrices and model-file values (arrays of numbers, arrays of rows).
#pragma once

#include "sensorflow/estimation/linalg.hpp"
#include "sensorflow/value.hpp"

namespace sensorflow::estimation {

inline Value vector_value(const Vector& v) {
    Value::Array a;
    for (double x : v) a.emplace_back(x);
    return Value(std::move(a));
}
inline Value matrix_value(const Matrix& m) {
    Value::Array rows;
    for (Eigen::Index i = 0; i < m.rows(); ++i) rows.push_back(vector_value(m.row(i).transpose()));
    return Value(std::move(rows));
}
inline Vector vector_from(const Value& v) {
    const std::vector<double> xs = v.as_reals();
    return Eigen::Map<const Vector>(xs.data(), static_cast<Eigen::Index>(xs.size()));
}
/// A matrix from an array of rows; a flat array is read as a single row.
inline Matrix matrix_from(const Value& v) {
    if (v.is_array() && (v.as_array().empty() || v.as_array().front().is_number()))
        return vector_from(v).transpose();
    const auto rows = v.as_real_rows();
    Matrix m(static_cast<Eigen::Index>(rows.size()),
             rows.empty() ? 0 : static_cast<Eigen::Index>(rows.front().size()));
    for (std::size_t i = 0; i < rows.size(); ++i)
        for (std::size_t j = 0; j < rows[i].size(); ++j)
            m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
    return m;
}

} // namespace sensorflow::estimation
