//! The keyword arguments of the binding's functions ([`Keywords`]), and what the options
//! classes share ([`OptionsClass`], [`options_class!`]): each class is frozen, compared by value,
//! picklable as its fields, built from keyword arguments checked as the core checks them, and
//! taken by the functions as one keyword argument (`options=`, `source=`, ...) whose fields,
//! given as keyword arguments, go over it (as tokenizers' `Truncation` over
//! `enable_truncation`'s keywords).

use pyo3::PyClass;
use pyo3::conversion::FromPyObjectOwned;
use pyo3::exceptions::{PyAttributeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::pyclass::boolean_struct::True;
use pyo3::types::PyDict;

use crate::arrays::parse;

/// The keyword arguments one function was called with, each checked against the names it takes.
pub(crate) struct Keywords<'py> {
    function: &'static str,
    given: Option<Bound<'py, PyDict>>,
}

impl<'py> Keywords<'py> {
    /// `function`'s keyword arguments; a name outside `accepted` is refused as Python refuses an
    /// unexpected keyword argument (`TypeError`), with the names there are.
    pub(crate) fn new(
        function: &'static str,
        given: Option<&Bound<'py, PyDict>>,
        accepted: &[&[&str]],
    ) -> PyResult<Self> {
        if let Some(d) = given {
            for key in d.keys() {
                let key: String = key.extract()?;
                if !accepted.iter().any(|names| names.contains(&key.as_str())) {
                    let names: Vec<&str> = accepted.concat();
                    return Err(PyTypeError::new_err(format!(
                        "{function}() got an unexpected keyword argument '{key}': it takes {}",
                        names.join(", ")
                    )));
                }
            }
        }
        Ok(Self {
            function,
            given: given.cloned(),
        })
    }

    /// The value given for `key`, None when it was not given or given as None.
    pub(crate) fn value(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        match &self.given {
            Some(d) => Ok(d.get_item(key)?.filter(|v| !v.is_none())),
            None => Ok(None),
        }
    }

    /// The value given for `key` as a `T`; a value of the wrong type names the argument.
    pub(crate) fn get<T: FromPyObjectOwned<'py>>(&self, key: &str) -> PyResult<Option<T>> {
        self.value(key)?
            .map(|v| v.extract::<T>().map_err(|e| self.wrong(key, e.into())))
            .transpose()
    }

    /// Whether `key` was given at all, None included: a field that None sets (`replace`).
    pub(crate) fn has(&self, key: &str) -> PyResult<bool> {
        match &self.given {
            Some(d) => d.contains(key),
            None => Ok(false),
        }
    }

    /// A count (an int, numpy's too), None when not given.
    pub(crate) fn count(&self, key: &str) -> PyResult<Option<usize>> {
        self.value(key)?
            .map(|v| crate::arrays::count(&v).map_err(|e| self.wrong(key, e)))
            .transpose()
    }

    /// A named option's value (`method="ekf"`), parsed by the core's `FromStr`.
    pub(crate) fn named<T: std::str::FromStr<Err = gaitcal::Error>>(
        &self,
        py: Python<'_>,
        key: &str,
    ) -> PyResult<Option<T>> {
        self.get::<String>(key)?.map(|s| parse(py, &s)).transpose()
    }

    /// A value's error naming the argument: a `TypeError` for a value of the wrong type, the
    /// value's own error (a `ParameterError` for a negative count) otherwise.
    fn wrong(&self, key: &str, e: PyErr) -> PyErr {
        Python::attach(|py| {
            if e.is_instance_of::<PyTypeError>(py) {
                PyTypeError::new_err(format!(
                    "{}() argument '{key}': {}",
                    self.function,
                    e.value(py)
                ))
            } else {
                e
            }
        })
    }
}

/// An options class: a frozen pyclass over one of the core's options structs, whose every
/// default is the core's.
pub(crate) trait OptionsClass: PyClass<Frozen = True> + Sync + Clone + Default {
    /// The class's Python name.
    const NAME: &'static str;
    /// The keyword argument the functions take an object of the class as.
    const ARGUMENT: &'static str;
    /// The fields, each also a keyword argument of the functions that take the class.
    const KEYWORDS: &'static [&'static str];

    /// Replaces the fields given in `kw` (a field given as None is set to None where None is
    /// one of its values), then checks the whole as the core checks it.
    fn set(&mut self, py: Python<'_>, kw: &Keywords<'_>) -> PyResult<()>;

    /// The fields as a dict (what the class's constructor takes back).
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>>;

    /// `base` (or the defaults) with the fields given in `kw` replaced.
    fn from_keywords(py: Python<'_>, kw: &Keywords<'_>, base: Option<&Self>) -> PyResult<Self> {
        let mut o = base.cloned().unwrap_or_default();
        o.set(py, kw)?;
        Ok(o)
    }

    /// The options of a call: the object given as [`Self::ARGUMENT`] with the fields given as
    /// keyword arguments over it.
    fn of_call(py: Python<'_>, kw: &Keywords<'_>) -> PyResult<Self> {
        let base = match kw.value(Self::ARGUMENT)? {
            Some(o) => Some(o.cast::<Self>().map(|b| b.get().clone()).map_err(|_| {
                PyTypeError::new_err(format!(
                    "{}() argument '{}': a gaitcal.{}, not {}",
                    kw.function,
                    Self::ARGUMENT,
                    <Self as OptionsClass>::NAME,
                    o.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            })?),
            None => None,
        };
        Self::from_keywords(py, kw, base.as_ref())
    }

    /// The keyword arguments a function takes for the class, without the fields in `skip`
    /// (those that do not apply to it).
    fn keywords_except(skip: &[&str]) -> Vec<&'static str> {
        let mut names = vec![Self::ARGUMENT];
        names.extend(Self::KEYWORDS.iter().filter(|k| !skip.contains(k)));
        names
    }

    /// A field's value by name (the getters').
    fn field<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.fields(py)?.get_item(name)?.ok_or_else(|| {
            PyAttributeError::new_err(format!(
                "'{}' object has no attribute '{name}'",
                <Self as OptionsClass>::NAME
            ))
        })
    }

    /// `Name(field=value, ...)`.
    fn repr(&self, py: Python<'_>) -> PyResult<String> {
        let mut parts = Vec::new();
        for (k, v) in self.fields(py)?.iter() {
            parts.push(format!("{}={}", k.str()?, v.repr()?));
        }
        Ok(format!(
            "{}({})",
            <Self as OptionsClass>::NAME,
            parts.join(", ")
        ))
    }
}

/// The Python methods every options class has: the keyword-only constructor, `keywords` (the
/// field names), `replace(**fields)`, `to_dict()`, a getter per field, pickling as
/// `functools.partial(Class, **fields)`, and `repr`. The fields listed here are the class's
/// `FIELDS`, the one list of its keyword arguments.
macro_rules! options_class {
    ($t:ty: $($field:ident),+ $(,)?) => {
        impl $t {
            /// The fields, in the order of `to_dict()`.
            pub(crate) const FIELDS: &'static [&'static str] = &[$(stringify!($field)),+];
        }

        #[pymethods]
        impl $t {
            $(
                #[getter]
                fn $field<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    <$t as $crate::keywords::OptionsClass>::field(self, py, stringify!($field))
                }
            )+

            #[new]
            #[pyo3(signature = (**fields))]
            fn new(
                py: Python<'_>,
                fields: Option<&Bound<'_, pyo3::types::PyDict>>,
            ) -> PyResult<Self> {
                let kw = $crate::keywords::Keywords::new(
                    <$t as $crate::keywords::OptionsClass>::NAME,
                    fields,
                    &[<$t as $crate::keywords::OptionsClass>::KEYWORDS],
                )?;
                <$t as $crate::keywords::OptionsClass>::from_keywords(py, &kw, None)
            }

            /// The names of the fields (the keyword arguments that the functions taking this
            /// class take for them).
            #[classattr]
            fn keywords() -> Vec<&'static str> {
                <$t as $crate::keywords::OptionsClass>::KEYWORDS.to_vec()
            }

            /// A copy with the fields given replaced.
            #[pyo3(signature = (**fields))]
            fn replace(
                &self,
                py: Python<'_>,
                fields: Option<&Bound<'_, pyo3::types::PyDict>>,
            ) -> PyResult<Self> {
                let kw = $crate::keywords::Keywords::new(
                    "replace",
                    fields,
                    &[<$t as $crate::keywords::OptionsClass>::KEYWORDS],
                )?;
                <$t as $crate::keywords::OptionsClass>::from_keywords(py, &kw, Some(self))
            }

            /// The fields as a dict (what the constructor takes back).
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                <$t as $crate::keywords::OptionsClass>::fields(self, py)
            }

            /// Pickled as its fields: `functools.partial(Class, **fields)`.
            fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, ())> {
                let partial = py.import("functools")?.getattr("partial")?;
                let cls = py.get_type::<Self>();
                let fields = <$t as $crate::keywords::OptionsClass>::fields(self, py)?;
                Ok((partial.call((cls,), Some(&fields))?, ()))
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                <$t as $crate::keywords::OptionsClass>::repr(self, py)
            }
        }
    };
}
pub(crate) use options_class;
